"""exo-pantoe-plot stride: one stride of a bag's ground truth as a filmstrip and a GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration.fast import run_fast
from exo_pantoe_sim.body import params
from exo_pantoe_sim.body.bag_pictures import main, read_stride
from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.filmstrip import StickFigure, draw_filmstrip
from tests.system.bagtools import read_msgs

REFERENCE = Path(__file__).resolve().parents[2] / "bags" / "reference" / "active_toe_seed1"


@pytest.fixture(scope="module")
def dynamic_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    s = scen.load("passive_toe").with_overrides(strides=1, seed=5)
    bag = tmp_path_factory.mktemp("dyn") / "bag"
    result = run_fast(s.with_node_parameter("hardware_node", "sim.wearer", "dynamic"), bag)
    assert result.failure == "" and result.strides == 1
    return bag


def test_the_drawn_pose_is_the_bags(dynamic_bag: Path, tmp_path: Path) -> None:
    p = params.load()
    figure = StickFigure(p)
    strip = read_stride(figure, dynamic_bag, stride=0, instants=6)
    assert strip.label == "bag"  # a complete stride: heel strike to heel strike
    assert 1.0 < strip.torque_time[-1] - strip.torque_time[0] < 1.2
    truth = read_msgs(dynamic_bag, ["/exo/sim/ground_truth"])["/exo/sim/ground_truth"]
    by_time = {m.header.stamp.sec + m.header.stamp.nanosec * 1e-9: m for m in truth}
    drawn = draw_filmstrip(figure, [strip], p["body_mass"] * p["gravity"], tmp_path / "s.png")
    for t, pts in zip(strip.times, drawn[strip.label], strict=True):
        m = by_time[min(by_time, key=lambda x: abs(x - t))]
        assert np.allclose(pts["trunk"][0], [m.pelvis_x, m.pelvis_z], atol=1e-9)
    first = drawn[strip.label][0]
    assert 0.0 < first["r"][3, 1] < 0.012  # recorded at heel strike: the exo heel on the ground
    # the arrow's foot point lies on the drawn sole, between heel and toe tip
    heel_x, tip_x = first["r"][3, 0], first["r"][5, 0]
    assert min(heel_x, tip_x) - 0.01 <= strip.grf[0, 0, 0] <= max(heel_x, tip_x) + 0.01


def test_the_command_draws_several_bags_and_a_gif(dynamic_bag: Path, tmp_path: Path) -> None:
    png, gif = tmp_path / "two.png", tmp_path / "a.gif"
    argv = ["stride", str(dynamic_bag), str(dynamic_bag), "--stride", "0", "--out", str(png)]
    assert main([*argv, "--gif", str(gif), "--gif-frames", "5", "--instants", "4"]) == 0
    with Image.open(png) as im, Image.open(gif) as g:
        assert im.format == "PNG" and getattr(g, "n_frames", 1) == 5


def test_a_run_that_ended_early_is_drawn_as_a_partial_stride(tmp_path: Path) -> None:
    # a weak wearer (strength 0.2) falls in its third stride (3.005 s: test_dynamic_wearer)
    s = scen.load("passive_toe").with_overrides(strides=4, seed=5)
    s = s.with_node_parameter("hardware_node", "sim.wearer", "dynamic")
    bag = tmp_path / "weak"
    assert run_fast(s.with_node_parameter("hardware_node", "sim.strength", 0.2), bag).failure
    assert "partial stride" not in read_stride(StickFigure(params.load()), bag, 1, 4).label
    strip = read_stride(StickFigure(params.load()), bag, stride=2, instants=4)
    assert "partial stride" in strip.label and strip.label.startswith("weak")
    with pytest.raises(BodyError, match="no stride 3"):
        read_stride(StickFigure(params.load()), bag, stride=3, instants=4)


def test_a_prescribed_or_old_bag_is_refused_naming_why(tmp_path: Path) -> None:
    with pytest.raises(BodyError, match="has no body pose"):
        read_stride(StickFigure(params.load()), REFERENCE, 0, 4)
    assert main(["stride", str(REFERENCE), "--out", str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()
