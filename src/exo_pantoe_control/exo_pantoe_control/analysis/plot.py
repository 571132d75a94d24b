"""PNG bar chart comparing bags, per joint (Fig. 11 style): energy per stride, mean ± SD; and,
when the bags carry the body's work integrals (--truth on dynamic-wearer bags), a panel of the
ankle's mechanical work by the device and by the wearer and the guide's work (mechanical work,
in its own panel: never stacked on battery energy)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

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

    joints = sorted({j for r in results for j in r.joints})
    work = any(r.ankle_work for r in results)
    panels = len(joints) + int(work)
    fig, axes = plt.subplots(1, panels, figsize=(5.5 * panels, 4.2), squeeze=False)
    bars: list[tuple[int, str, Any, Any]]
    for ax, joint in zip(axes[0][: len(joints)], joints, strict=True):
        bars = []
        for i, r in enumerate(results):
            je = r.joints.get(joint)
            if je is None:
                continue
            stats = [je.mean_sd(m) for m, _ in SHOWN]
            # "*": the figures include strides with a gap (--include-gaps)
            label = f"{r.name}{' *' if r.include_gaps and r.gappy else ''} (n={je.n_strides})"
            bars.append((i, label, [st[0] for st in stats], [st[1] for st in stats]))
        _panel(ax, SHOWN, f"{joint}: energy per stride", bars, len(results))
    if work:
        bars = []
        for i, r in enumerate(results):
            if not r.ankle_work:
                continue
            values = np.array([[getattr(w, f) for f, _ in WORK_SHOWN] for w in r.ankle_work])
            sd = values.std(axis=0, ddof=1) if len(values) > 1 else None
            bars.append((i, f"{r.name} (n={len(values)})", values.mean(axis=0), sd))
        title = "ankle: mechanical work per stride (ground truth)"
        _panel(axes[0][-1], WORK_SHOWN, title, bars, len(results))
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


def _panel(
    ax: Any,
    shown: Sequence[tuple[str, str]],
    title: str,
    bars: Sequence[tuple[int, str, Any, Any]],
    n_bags: int,
) -> None:
    """One panel of grouped bars: per bag (its index i, label, means, SDs or None) a bar per
    quantity of `shown`, bag i in colour Ci at its slot in every panel."""
    width = 0.8 / max(1, n_bags)
    x = np.arange(len(shown))
    for i, label, means, sds in bars:
        ax.bar(
            x + (i - (n_bags - 1) / 2) * width,
            means,
            width,
            yerr=sds,
            capsize=3,
            label=label,
            color=f"C{i}",  # one colour per bag in every panel
        )
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xticks(x, [label for _, label in shown], rotation=20)
    ax.set_title(title)
    ax.set_ylabel("J per stride (mean ± SD)")
    ax.legend(fontsize=8)
