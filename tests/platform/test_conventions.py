"""docs/conventions.md, checked end to end on recordings read back with rosbags: the committed
reference bag (what other tools and the docs use) and a bag the current code records now (fast
mode, same HAL conversion and packing as the nodes), so a sign regression fails here too.

The plant-side half of the chain (+ current -> + motor angle -> spring extends when the joint
is held) is tests/sim/test_backend.py::test_sign_chain_from_current_to_joint_motion; the
published-table conversion is tests/impedance/test_conversion.py.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path
from typing import Any

import pytest
from rosbags.highlevel import AnyReader

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "reference" / "active_toe_seed1"


def _fresh_bag(out: Path) -> Path:
    proc = subprocess.run(
        ["exo-pantoe-run", "--fast", "--strides", "2", "--no-analysis", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    bag = [ln[5:] for ln in proc.stdout.splitlines() if ln.startswith("bag: ")]
    assert proc.returncode == 0 and bag, proc.stdout + proc.stderr
    return Path(bag[0])


@pytest.fixture(scope="module", params=["reference", "recorded_now"])
def states(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> dict[str, list[Any]]:
    bag = BAG if request.param == "reference" else _fresh_bag(tmp_path_factory.mktemp("fresh"))
    out: dict[str, list[Any]] = {}
    wanted = {"/exo/ankle/sea_state", "/exo/toe/sea_state", "/exo/sim/ground_truth"}
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _t, raw in reader.messages(connections=conns):
            out.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    return out


def test_the_table_exists() -> None:
    text = (ROOT / "docs" / "conventions.md").read_text()
    for row in ("ankle angle", "toe angle", "spring deflection", "motor current", "foot forces"):
        assert row in text


@pytest.mark.parametrize("joint", ["ankle", "toe"])
def test_joint_torque_is_moment_arm_times_spring_force(states: dict[str, list[Any]], joint: str):
    for m in states[f"/exo/{joint}/sea_state"]:
        assert m.joint_torque == pytest.approx(m.moment_arm * m.spring_force, abs=1e-9)


@pytest.mark.parametrize("joint", ["ankle", "toe"])
def test_spring_force_is_k_times_deflection(states: dict[str, list[Any]], joint: str) -> None:
    from exo_pantoe_control.device import DEVICE

    k = DEVICE.joint(joint).spring_stiffness
    for m in states[f"/exo/{joint}/sea_state"]:
        expected = k * m.spring_deflection
        if DEVICE.joint(joint).tension_only:
            expected = max(0.0, expected)
        assert m.spring_force == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_tension_only_toe_spring_gives_toe_torque_never_positive(states: dict[str, list[Any]]):
    toe = states["/exo/toe/sea_state"]
    assert all(m.spring_force >= 0.0 for m in toe)
    assert all(m.moment_arm < 0.0 for m in toe)
    assert all(m.joint_torque <= 0.0 for m in toe)
    assert any(m.joint_torque < -0.1 for m in toe)  # and the toe does push off


def test_angles_in_si_and_signed_as_the_table_says(states: dict[str, list[Any]]) -> None:
    ankle = [m.joint_angle for m in states["/exo/ankle/sea_state"]]
    toe = [m.joint_angle for m in states["/exo/toe/sea_state"]]
    # rad, not deg: inside Table I's ranges (-16..27 deg, 0..90 deg)
    assert math.radians(-16.5) < min(ankle) and max(ankle) < math.radians(27.5)
    assert math.radians(-1.0) < min(toe) and max(toe) < math.radians(90.0)
    # plantarflexion + : push-off (~60-68 % of the cycle) is the most plantarflexed moment
    gt = states["/exo/sim/ground_truth"]
    peak = max(range(len(ankle)), key=ankle.__getitem__)
    assert 55.0 < gt[peak].cycle_percent < 75.0
    # toe dorsiflexion + : the toe bends up during push-off
    peak_toe = max(range(len(toe)), key=toe.__getitem__)
    assert 50.0 < gt[peak_toe].cycle_percent < 80.0
