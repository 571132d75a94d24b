"""exo-pantoe-energy --truth on a dynamic-wearer bag: the ankle's mechanical work per stride."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from exo_pantoe_control.analysis.cli import main
from exo_pantoe_control.analysis.errors import AnalysisError, NoStrideError
from exo_pantoe_control.analysis.report import analyse
from exo_pantoe_control.analysis.synthetic import gait_bag

AMP = 2.0  # J


def _bag(path: Path, truth_signals: dict[str, Any]) -> Path:
    gait_bag(
        path,
        3.0,
        1.0,
        scenario="active_toe",
        signals={"ankle": {"bus_voltage": 24.0, "bus_current": 0.1}},
        truth_signals=truth_signals,
    )
    return path


@pytest.fixture(scope="module")
def dynamic_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # device: AMP sin(2 pi t) -> per 1 s stride +2 AMP, -2 AMP, net 0; wearer: 5 t -> +5 J;
    # guide x: -0.5 t -> net -0.5 J, |work| 0.5 J
    return _bag(
        tmp_path_factory.mktemp("dyn") / "bag",
        {
            "work_device_ankle": lambda t: AMP * np.sin(2 * np.pi * t),
            "work_exo_ankle": lambda t: 5.0 * t,
            "work_guide_x": lambda t: -0.5 * t,
            "work_guide_z": 0.0,
            "work_guide_pitch": 0.0,
        },
    )


def test_per_stride_parts_net_share_and_guide(dynamic_bag: Path) -> None:
    result = analyse(dynamic_bag, truth=True)
    assert len(result.ankle_work) == result.n_used == 3  # 3.0 s, heel strikes every 1 s
    for w in result.ankle_work:
        assert w.device_positive == pytest.approx(2 * AMP, rel=1e-4)
        assert w.device_negative == pytest.approx(-2 * AMP, rel=1e-4)
        assert w.device_net == pytest.approx(0.0, abs=1e-6)
        assert w.wearer_positive == pytest.approx(5.0, rel=1e-6) and w.wearer_negative == 0.0
        assert w.device_share == pytest.approx(2 * AMP / (2 * AMP + 5.0), rel=1e-4)
        assert w.guide_net == pytest.approx(-0.5, rel=1e-6)
        assert w.guide_absolute == pytest.approx(0.5, rel=1e-6)


def test_the_cli_prints_them_after_the_energy_table(
    dynamic_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([str(dynamic_bag), "--truth"]) == 0
    out = capsys.readouterr().out
    assert "ankle mechanical work per stride [J]" in out
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("1 |"))
    assert [float(x) for x in line.split("|")[1:3]] == pytest.approx([4.0, -4.0], rel=1e-3)


def test_prescribed_and_phase_based_analyses_have_none(tmp_path: Path, dynamic_bag: Path) -> None:
    assert analyse(dynamic_bag, truth=False).ankle_work == ()  # only with --truth
    prescribed = _bag(tmp_path / "p", {"work_device_ankle": math.nan})
    assert analyse(prescribed, truth=True).ankle_work == ()


def test_settling_strides_are_left_out_and_keep_their_numbers(
    dynamic_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    whole = analyse(dynamic_bag, truth=True)
    settled = analyse(dynamic_bag, truth=True, settle=1)
    assert whole.stride_numbers == (1, 2, 3) and settled.stride_numbers == (2, 3)
    assert settled.ankle_work == whole.ankle_work[1:]
    for joint, je in settled.joints.items():
        assert je.per_stride["battery_energy"] == pytest.approx(
            whole.joints[joint].per_stride["battery_energy"][1:]
        )
    assert main([str(dynamic_bag), "--truth", "--settle", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    labels = [ln.split("|")[0].strip() for ln in lines if ln.count("|") == 9]
    assert labels[-3:] == ["2", "3", "mean"]  # numbered as walked, then their mean
    mean = next(ln for ln in lines if ln.strip().startswith("mean |"))
    assert float(mean.split("|")[1]) == pytest.approx(2 * AMP, rel=1e-3)


@pytest.mark.parametrize("settle", [-1, 1.5, True])
def test_a_bad_settle_is_refused_naming_it(dynamic_bag: Path, settle: Any) -> None:
    with pytest.raises(AnalysisError, match=r"settle: .* \[0, 1000\]"):
        analyse(dynamic_bag, truth=True, settle=settle)


def test_settling_every_stride_leaves_none_and_says_why(dynamic_bag: Path) -> None:
    with pytest.raises(NoStrideError, match="all within the 3 settling stride"):
        analyse(dynamic_bag, truth=True, settle=3)


def test_the_plot_gets_an_ankle_work_panel(tmp_path: Path, dynamic_bag: Path) -> None:
    from PIL import Image

    from exo_pantoe_control.analysis.plot import bar_chart

    with_work, without = tmp_path / "w.png", tmp_path / "n.png"
    bar_chart([analyse(dynamic_bag, truth=True)], with_work)
    bar_chart([analyse(dynamic_bag, truth=False)], without)
    with Image.open(with_work) as a, Image.open(without) as b:
        joints = 1  # the synthetic bag records the ankle's SeaState only
        assert a.size[0] == pytest.approx(b.size[0] * (joints + 1) / joints, rel=0.02)
