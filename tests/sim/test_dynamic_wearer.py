"""The sim backend with the dynamic wearer: the SEA plants on the MuJoCo body (issue 14)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from exo_pantoe_control.gait_phase.events import Event
from exo_pantoe_control.hardware.backend import BackendError, JointCommand, load_backend
from exo_pantoe_control.orchestrate import main
from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration.fast import run_fast
from exo_pantoe_control.orchestration.run import plant_parameters
from tests.system.bagtools import read_msgs

ZERO = {"ankle": JointCommand(0.0), "toe": JointCommand(0.0)}


def _dynamic(**params: Any) -> Any:
    backend = load_backend("sim")
    backend.configure({"seed": 3, "wearer": "dynamic", **params})
    return backend


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"free_limb": True}, "free_limb needs the prescribed wearer"),
        ({"speed": 1.5}, r"speed 1\.5 m/s: no shipped reference gait"),
        ({"speed_schedule": [0.0, 1.0, 5.0, 1.2]}, "speed_schedule needs the prescribed"),
        ({"strength": 2.0}, r"strength: 2\.0 is outside the allowed range \[0, 1\.5\]"),
    ],
)
def test_what_the_dynamic_wearer_refuses_says_why(params: dict[str, Any], message: str) -> None:
    with pytest.raises(BackendError, match=message):
        _dynamic(**params)


def test_a_stride_on_the_body_senses_its_contact_and_marks_its_events() -> None:
    backend = _dynamic(noise_scale=0.0)
    dyn = backend.dynamic
    events: list[int] = []
    n = int(2.2 * dyn.gait.n)
    for _ in range(n):
        backend.write(ZERO, 1e-3)
        fb = backend.read()
        gt = fb.ground_truth
        heel, fore, toe = dyn.region_loads()
        # the foot sensors read the body's region forces (FSR offsets aside, noise off)
        assert fb.foot.heel_force == pytest.approx(min(heel, 1000.0) + 4.0, abs=1e-9)
        assert fb.foot.forefoot_force == pytest.approx(min(fore, 1000.0) - 3.0, abs=1e-9)
        assert gt.vertical_grf >= heel + fore + toe - 1e-6  # the sole also has a midfoot
        if gt.event:
            events.append(gt.event)
        assert 0.0 <= gt.cycle_percent < 100.0
    hs = [i for i, e in enumerate(events) if e == Event.HS]
    assert len(hs) == 2, events
    order = [Event.HS, Event.FF, Event.MS, Event.HO, Event.TO]
    assert events[hs[0] : hs[1]] == order
    assert gt.stride == 2 and gt.speed == 1.1  # the start (t = 0) is stride 0


def test_the_foot_forces_equal_mujocos_contact_forces_region_by_region() -> None:
    """The contact sensors' reading against mj_contactForce contact by contact: region forces,
    and the centre of pressure as a force plate has it (zero pitch moment about its floor
    point), within 1 mm of the normal-weighted mean of the contact points."""
    backend = _dynamic()
    dyn = backend.dynamic
    m, d = dyn.sim.model, dyn.sim.data
    body = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b): b for b in ("rearfoot_r", "toe_r")}
    rear = next(i for i, b in body.items() if b == "rearfoot_r")
    checked = 0
    f6 = np.zeros(6)
    for k in range(1200):
        backend.write(ZERO, 1e-3)
        if k % 40:
            continue
        normal, tangential = np.zeros(3), np.zeros(3)
        force = np.zeros(3)
        total = moment = floor_moment = 0.0
        axis = d.xmat[rear].reshape(3, 3)[:, 0]
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if b1 not in body and b2 not in body:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            world = c.frame.reshape(3, 3).T @ f6[:3]  # on geom2
            if b1 in body:
                world = -world
            s = float(np.dot(c.pos - d.xpos[rear], axis)) + 0.068
            on_toe = body[b1 if b1 in body else b2] == "toe_r"
            region = 2 if on_toe else 0 if s <= 0.070 else 1 if s >= 0.120 else -1
            if region >= 0:
                normal[region] += f6[0]
                tangential[region] += world[0]
            total += f6[0]
            moment += f6[0] * s
            force += world
            floor_moment += c.pos[0] * world[2] - c.pos[2] * world[0]
        feet = dyn.foot_forces.read(d)
        assert np.allclose(feet.normal, normal, rtol=1e-9, atol=1e-9)
        assert np.allclose(feet.tangential, tangential, rtol=1e-9, atol=1e-9)
        assert feet.vertical == pytest.approx(force[2], abs=1e-9)
        assert feet.horizontal == pytest.approx(force[0], abs=1e-9)
        if total > 1.0:
            cop_x = floor_moment / force[2]
            assert feet.cop_x == pytest.approx(cop_x, abs=1e-9)
            pos = d.xpos[rear]
            s_floor = (cop_x - pos[0]) * axis[0] - pos[2] * axis[2] + 0.068
            assert feet.center_of_pressure == pytest.approx(s_floor, abs=1e-9)
            assert feet.center_of_pressure == pytest.approx(moment / total, abs=1e-3)
            assert -0.01 < feet.center_of_pressure < 0.28  # on the 265 mm sole
            checked += 1
        else:
            assert math.isnan(feet.center_of_pressure)
    assert checked >= 10


def test_the_ground_truth_books_the_bodys_energy_and_pose() -> None:
    backend = _dynamic()
    fb = backend.read()
    for _ in range(1149):  # one stride of the reference clock
        backend.write({"ankle": JointCommand(0.3), "toe": JointCommand(0.1)}, 1e-3)
        fb = backend.read()
    gt = fb.ground_truth
    works = {f: getattr(gt, f) for f in gt._fields if f.startswith("work_")}
    assert len(works) == 16 and all(math.isfinite(w) for w in works.values())
    flow = sum(abs(w) for w in works.values())
    assert abs(gt.energy_change - sum(works.values())) <= 0.01 * flow
    assert works["work_contact"] < 0.0  # the contact dissipates
    assert works["work_device_ankle"] != 0.0
    assert gt.pelvis_x == pytest.approx(1.1 * 1.149, rel=0.1)  # walked a stride at 1.1 m/s
    assert 0.8 < gt.pelvis_z < 1.0
    assert gt.exo_knee_wearer_power == pytest.approx(
        gt.exo_knee_wearer_torque * backend.dynamic.sim.joint_velocities()[1]
    )


def test_the_prescribed_wearer_has_no_body_in_its_ground_truth() -> None:
    backend: Any = load_backend("sim")
    backend.configure({"seed": 3})
    backend.write(ZERO, 1e-3)
    gt = backend.read().ground_truth
    assert gt is not None
    assert math.isnan(gt.pelvis_x) and math.isnan(gt.work_contact)
    assert math.isnan(gt.other_knee_wearer_torque)
    assert gt.heel_normal_force > 0.0  # heel strike at t = 0: the prescribed contact model
    assert gt.exo_ankle_wearer_power == pytest.approx(
        gt.ankle_wearer_torque * backend.plant("ankle").joint_velocity
    )


def test_the_rigid_plate_has_no_toe_joint_and_a_locked_toe_sea() -> None:
    backend = _dynamic(rigid_plate=True)
    dyn = backend.dynamic
    assert dyn.foot_case == "rigid_plate" and dyn.coupling.names == ("ankle",)
    for _ in range(300):
        backend.write({"ankle": JointCommand(0.0), "toe": JointCommand(0.5)}, 1e-3)
        gt = backend.read().ground_truth
        assert gt.toe_angle == 0.0 and gt.toe_wearer_torque == 0.0
        assert gt.work_exo_toe == 0.0 and gt.exo_toe_wearer_power == 0.0
    # the toe motor still winds its spring against the locked joint
    assert backend.plant("toe").spring_deflection() > 1e-4


def test_the_rigid_plate_walks_its_own_gait_and_the_toe_cases_the_shipped_one() -> None:
    from exo_pantoe_sim.body import reference

    rigid = _dynamic(rigid_plate=True).dynamic.gait
    assert rigid.provenance["foot_case"].startswith("rigid_plate")
    assert np.array_equal(rigid.q, reference.load(1.1, foot_case="rigid_plate").q)
    toe = _dynamic().dynamic.gait
    assert "foot_case" not in toe.provenance
    assert np.array_equal(toe.q, reference.load(1.1).q) and not np.array_equal(toe.q, rigid.q)
    # a speed with no rigid-plate gait of its own walks that speed's shipped gait
    slow = _dynamic(rigid_plate=True, speed=0.9).dynamic.gait
    assert np.array_equal(slow.q, reference.load(0.9).q)


def test_a_write_that_is_not_a_whole_tick_carries_the_rest() -> None:
    a, b = _dynamic(), _dynamic()
    for _ in range(4):
        a.write(ZERO, 1.5e-3)  # 6 ms in 4 writes: 1, 2, 1, 2 ticks
    for _ in range(6):
        b.write(ZERO, 1e-3)
    assert a.dynamic.sim.tick_count == b.dynamic.sim.tick_count == 6
    assert np.array_equal(a.dynamic.sim.data.qpos, b.dynamic.sim.data.qpos)


def test_same_inputs_same_run_bit_for_bit() -> None:
    runs = []
    for _ in range(2):
        backend = _dynamic()
        trace = []
        for k in range(1300):  # into the exo foot's swing (its centre of pressure NaN)
            backend.write(
                {j: JointCommand(0.4 * math.sin(0.01 * k)) for j in ("ankle", "toe")}, 1e-3
            )
            trace.append(backend.read())
        runs.append(trace)
    assert any(math.isnan(fb.ground_truth.center_of_pressure) for fb in runs[0])
    # bit for bit: the ground truth's floats as bytes (NaN payloads included) ...
    for a, b in zip(*runs, strict=True):
        assert a.ground_truth is not None and b.ground_truth is not None
        assert np.array(a.ground_truth).tobytes() == np.array(b.ground_truth).tobytes()
    # ... and equal as objects, NaNs too (the ground truth's NaNs are the math.nan object)
    assert runs[0] == runs[1]


def test_the_command_line_picks_the_wearer_and_refuses_the_study_while_not_ready(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # The flag follows the body's validation verdict (tests/sim/test_body_validation.py; True
    # since the 1.1 m/s gait passes every row): the refusal is checked with it off.
    from exo_pantoe_control import orchestrate

    s = scen.load("active_toe").with_node_parameter("hardware_node", "sim.wearer", "dynamic")
    assert plant_parameters(s)["wearer"] == "dynamic"
    assert plant_parameters(scen.load("active_toe")).get("wearer", "prescribed") == "prescribed"
    monkeypatch.setattr(orchestrate, "DYNAMIC_STUDY_READY", False)
    assert main(["--compare", "--wearer", "dynamic", "--fast"]) == 2
    assert "has not passed its validation check" in capsys.readouterr().err


def _walks_nominally(
    case: str, strength: float, strides: int, tmp_path: Path, speed: float = 1.1
) -> list[Any]:
    """Walk `strides` strides of a foot case on the body (the whole stack, fast mode, seed 2)
    and check it walked nominally: no failure, every event in order, the body standing on the
    exo foot, the ankle SEA enabled throughout and under the device's 8 rad/s. Returns the
    ground truth."""
    s = scen.load(case).with_overrides(strides=strides, seed=2, speed=speed)
    s = s.with_node_parameter("hardware_node", "sim.strength", strength)
    result = run_fast(
        s.with_node_parameter("hardware_node", "sim.wearer", "dynamic"), tmp_path / "b"
    )
    assert result.failure == "" and result.strides == strides
    msgs = read_msgs(tmp_path / "b", ["/exo/sim/ground_truth", "/exo/ankle/sea_state"])
    truth: list[Any] = msgs["/exo/sim/ground_truth"]
    events = [1, 2, 3, 4, 5] * (strides - 1) + [1]
    assert [m.event for m in truth if m.event][: len(events)] == events
    assert max(m.vertical_grf for m in truth) > 500.0  # the body stands on the exo foot
    assert all(m.status & 1 for m in msgs["/exo/ankle/sea_state"][1:])  # enabled throughout
    assert max(abs(m.joint_velocity) for m in msgs["/exo/ankle/sea_state"]) < 8.0
    return truth


@pytest.mark.parametrize("strength", [1.0, 0.5, 0.25])
@pytest.mark.parametrize("case", ["passive_toe", "active_toe"])
def test_nominal_walking_on_the_body_latches_no_safety_fault(
    case: str, strength: float, tmp_path: Path
) -> None:
    # Issue 14: nominal walking in the hinged-toe foot cases, full strength, an exo ankle of
    # half a healthy one's capacity (it saturates at the push-off peak) and of a quarter (the
    # paper's subject, on the gait trained at that strength: docs/wearer.md "A weak ankle's own
    # gait"; on the shared gait it fell within three strides), the whole stack in fast mode.
    # (The rigid plate, on its own gait: the next test.)
    truth = _walks_nominally(case, strength, 2, tmp_path)
    peak = max(m.ankle_wearer_torque for m in truth)  # the exo ankle's capacity: 180 N m x s
    assert peak == pytest.approx(180.0 * strength) if strength < 1.0 else 90.0 < peak < 180.0


@pytest.mark.parametrize("strength", [1.0, 0.5, 0.25])
def test_the_rigid_plate_walks_its_own_gait_with_no_safety_fault(
    strength: float, tmp_path: Path
) -> None:
    # Issue 14: the rigid plate on its own gait (the 1.1 m/s gait trajectory-optimised on the
    # welded toe, docs/wearer.md "Rigid plate"), the whole stack in fast mode. On the gait found
    # with a toe joint the plate pivoted on its tip and the exo ankle passed the device's
    # 8 rad/s at the second push-off (FAULT_LIMIT at 1.82 s with this seed): 3 strides walk
    # past it, at full strength, half and a quarter (the paper's subject; at 1.1 m/s the plate
    # keeps its full-strength gait at every strength). The plate stays welded (toe angle 0)
    # and the body stands on it.
    truth = _walks_nominally("rigid_plate", strength, 3, tmp_path)
    assert all(m.toe_angle == 0.0 for m in truth)


@pytest.mark.parametrize(
    ("speed", "case"),
    [(v, case) for v in (0.9, 1.3) for case in ("rigid_plate", "passive_toe", "active_toe")],
)
def test_the_weak_ankle_walks_every_foot_at_the_other_speeds_on_their_gaits(
    speed: float, case: str, tmp_path: Path
) -> None:
    # Issue 14's strength-0.25 rows at 0.9 and 1.3 m/s: each foot on the gait trained for it
    # at that speed and strength (docs/wearer.md "A weak ankle's own gait"); on the shared
    # gaits each faulted or fell within 5 s (docs/fig11.md)
    truth = _walks_nominally(case, 0.25, 3, tmp_path, speed=speed)
    assert max(m.ankle_wearer_torque for m in truth) == pytest.approx(45.0)  # at its cap
    assert truth[-1].speed == speed


def test_a_fall_of_the_body_is_a_latched_fault_not_a_crash(tmp_path: Path) -> None:
    # A weak wearer (strength 0.2: the exo ankle's torque capacity x 0.2, 36 N m) on the
    # passive toe at 1.1 m/s sinks in its 2nd and 3rd stance and ends on the guide-force check
    # at 3.005 s (measured). The HAL must latch it and still write its open circuit (that
    # write raised before: a crash instead of the cause).
    s = scen.load("passive_toe").with_overrides(strides=4, seed=1)
    s = s.with_node_parameter("hardware_node", "sim.wearer", "dynamic")
    result = run_fast(s.with_node_parameter("hardware_node", "sim.strength", 0.2), tmp_path / "b")
    assert "FAULT_DRIVE: the body's run ended" in result.failure
    assert "guide_force" in result.failure
    assert 2.8 < result.sim_time < 3.2


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--strength", "0.5"], "--strength 0.5: the strength is the dynamic wearer's"),
        (["--speed", "5"], "speed: 5.0 m/s outside [0.2, 2.5]"),
    ],
)
def test_the_command_line_refuses_a_bad_speed_or_a_strength_without_the_body(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "--fast", "--strides", "1"]) == 2
    assert message in capsys.readouterr().err


def test_the_command_line_sets_the_bodys_speed_and_strength(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--fast", "--wearer", "dynamic", "--scenario", "passive_toe", "--strides", "1"]
    argv += ["--speed", "0.9", "--no-analysis"]
    assert main([*argv, "--strength", "1.0", "--out", str(tmp_path)]) == 0
    (bag,) = (p for p in tmp_path.iterdir() if p.is_dir() and not p.name.startswith("."))
    truth = read_msgs(bag, ["/exo/sim/ground_truth"])["/exo/sim/ground_truth"]
    assert truth[-1].speed == pytest.approx(0.9)  # the 0.9 m/s gait's clock
    assert truth[-1].stride_time == pytest.approx(1.270, abs=1e-3)
    # the strength reaches the body's backend, which refuses 2.0 naming it and its range
    capsys.readouterr()
    assert main([*argv, "--strength", "2.0", "--out", str(tmp_path / "x")]) != 0
    assert "strength: 2.0 is outside the allowed range [0, 1.5]" in capsys.readouterr().err


def test_the_study_goes_on_past_a_foot_case_that_cannot_walk(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # A foot case that cannot walk: the rigid plate on the gait found with the toe joint (its
    # own gait withheld), whose exo ankle passes the device's 8 rad/s at its second push-off
    # (docs/wearer.md, "Rigid plate"). The study reports the two that walk, from their 4th
    # stride (1-3 settle), and fails saying which case is missing.
    from exo_pantoe_control import orchestrate
    from exo_pantoe_sim.body import reference

    shipped = reference.load

    def without_own_gaits(
        speed: float = 1.1,
        path: str | None = None,
        foot_case: str | None = None,
        strength: float = 1.0,
    ) -> reference.ReferenceGait:
        return shipped(speed, path)

    monkeypatch.setattr(reference, "load", without_own_gaits)
    monkeypatch.setattr(orchestrate, "DYNAMIC_STUDY_READY", True)
    argv = ["--compare", "--wearer", "dynamic", "--fast", "--strides", "4", "--out", str(tmp_path)]
    assert main(argv) == 1
    out, err = capsys.readouterr()
    assert "not in the comparison: rigid_plate (the run failed" in out
    assert "FAILED: hardware_node: latched fault" in err
    for case in ("passive_toe", "active_toe"):
        table = out.split(f"{case}: ankle mechanical work per stride [J]", 1)[1].splitlines()
        rows = [ln.split("|")[0].strip() for ln in table[2:4]]
        assert rows == ["4", "mean"], table[:4]
    assert "note: the simulated wearer drives each joint" not in out
    assert len(list(tmp_path.glob("compare_*.png"))) == 1


def test_a_confirmed_mid_stance_keeps_the_valleys_time() -> None:
    backend = _dynamic()
    times: dict[int, list[tuple[float, float]]] = {}
    for _ in range(4700):  # 4 strides
        backend.write(ZERO, 1e-3)
        gt = backend.read().ground_truth
        assert gt is not None
        if gt.event:
            times.setdefault(gt.event, []).append((gt.event_time, backend.dynamic.sim.data.time))
        else:
            assert math.isnan(gt.event_time)
    assert set(times) == {1, 2, 3, 4, 5}
    for event, pairs in times.items():
        for marked, now in pairs:
            if event == 3:  # MS: confirmed after the valley (or at the heel's leaving)
                assert now - 0.3 < marked <= now
            else:
                assert marked == pytest.approx(now, abs=1e-12)
    late = [now - marked for marked, now in times[3]]
    assert len(late) >= 4 and sum(d > 0.001 for d in late) >= len(late) - 1  # all but the start's
