"""PNG bar chart comparing bags, per joint (Fig. 11 style): energy per stride, mean ± SD; and,
when the bags carry the body's work integrals (--truth on dynamic-wearer bags), a panel of the
ankle's mechanical work by the device and by the wearer and the guide's work (mechanical work,
in its own panel: never stacked on battery energy)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .report import BagEnergy

SHOWN: tuple[tuple[str, str], ...] = (
    ("battery_energy", "battery"),
    ("copper_loss", "copper loss"),
    ("driver_loss", "driver loss"),
    ("joint_work_positive", "joint work +"),
    ("joint_work_negative", "joint work −"),
)


def bar_chart(results: Sequence[BagEnergy], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    joints = sorted({j for r in results for j in r.joints})
    work = any(r.ankle_work for r in results)
    panels = len(joints) + int(work)
    fig, axes = plt.subplots(1, panels, figsize=(5.5 * panels, 4.2), squeeze=False)
    width = 0.8 / max(1, len(results))
    x = np.arange(len(SHOWN))
    for ax, joint in zip(axes[0][: len(joints)], joints, strict=True):
        for i, r in enumerate(results):
            je = r.joints.get(joint)
            if je is None:
                continue
            stats = [je.mean_sd(m) for m, _ in SHOWN]
            ax.bar(
                x + (i - (len(results) - 1) / 2) * width,
                [s[0] for s in stats],
                width,
                yerr=[s[1] for s in stats],
                capsize=3,
                # "*": the figures include strides with a gap (--include-gaps)
                label=f"{r.name}{' *' if r.include_gaps and r.gappy else ''} (n={je.n_strides})",
                color=f"C{i}",  # one colour per bag in every panel
            )
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_xticks(x, [label for _, label in SHOWN], rotation=20)
        ax.set_title(f"{joint}: energy per stride")
        ax.set_ylabel("J per stride (mean ± SD)")
        ax.legend(fontsize=8)
    if work:
        _work_panel(axes[0][-1], results)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


WORK_SHOWN: tuple[tuple[str, str], ...] = (
    ("device_positive", "device +"),
    ("device_negative", "device −"),
    ("wearer_positive", "wearer +"),
    ("wearer_negative", "wearer −"),
    ("guide_net", "guide net"),
)


def _work_panel(ax: Any, results: Sequence[BagEnergy]) -> None:
    import numpy as np

    width = 0.8 / max(1, len(results))
    x = np.arange(len(WORK_SHOWN))
    for i, r in enumerate(results):
        if not r.ankle_work:
            continue
        values = np.array([[getattr(w, f) for f, _ in WORK_SHOWN] for w in r.ankle_work])
        ax.bar(
            x + (i - (len(results) - 1) / 2) * width,
            values.mean(axis=0),
            width,
            yerr=values.std(axis=0, ddof=1) if len(values) > 1 else None,
            capsize=3,
            label=f"{r.name} (n={len(values)})",
            color=f"C{i}",
        )
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xticks(x, [label for _, label in WORK_SHOWN], rotation=20)
    ax.set_title("ankle: mechanical work per stride (ground truth)")
    ax.set_ylabel("J per stride (mean ± SD)")
    ax.legend(fontsize=8)
