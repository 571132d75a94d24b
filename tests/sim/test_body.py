"""The MuJoCo body (issue 13): body file, MJCF, wearer control, sensing, run checks, state."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body.errors import BodyParameterError, RunEndedError
from exo_pantoe_sim.body.mjcf import SENSOR_NAMES, WEARER_JOINTS, generate, standing_pelvis_height
from exo_pantoe_sim.body.reference import ReferenceGait, normative_start, time_scaled
from exo_pantoe_sim.body.sim import BodySim, compile_model, walk

mujoco = pytest.importorskip("mujoco")
P = body_params.load()
SEGMENTS = (
    "hat",
    "thigh_r",
    "shank_r",
    "rearfoot_r",
    "toe_r",
    "thigh_l",
    "shank_l",
    "rearfoot_l",
    "toe_l",
)


def _gait(p: body_params.BodyParams = P, stride_time: float = 1.149) -> ReferenceGait:
    return normative_start(p, 1.1, stride_time)


def _standing(p: body_params.BodyParams) -> ReferenceGait:
    """A reference that stands still: zero angles, guide at the start height, speed ~0."""
    g = _gait(p)
    g.q[:] = 0.0
    g.qd[:] = 0.0
    g.ff[:] = 0.0
    g.speed = 0.3
    g.guide[:, 0] = 0.0
    g.guide[:, 2] = 0.0
    return g


# ---- body file ------------------------------------------------------------------------------
def test_every_number_of_the_body_file_has_a_unit_and_a_source() -> None:
    for key in P:
        e = P.entry(key)
        assert e.source.strip() and e.unit.strip(), key


def test_segment_masses_are_winters_fractions_and_sum_to_the_body_mass() -> None:
    wearer = P.segment_mass("hat") + 2 * sum(
        P.segment_mass(s) for s in ("thigh", "shank", "rearfoot", "toe")
    )
    assert wearer == pytest.approx(75.0, rel=1e-9)
    assert P.segment_mass("thigh") == pytest.approx(7.5)
    assert P.segment_mass("shank") == pytest.approx(0.0465 * 75)
    model = compile_model(P)
    assert mujoco.mj_getTotalmass(model) == pytest.approx(75.0 + 1.2 + 0.5)


def test_foot_inertia_uses_winters_own_foot_length_and_agrees_with_de_leva() -> None:
    # Winter's fractions on the malleolus -> MT head line (0.144 m from Table I), not gait2d's
    # heel-to-toe length: the whole-foot inertia lands near de Leva's male foot (0.0137 M,
    # rg 0.257 of 0.1482 H about the COM), not at the 4x larger gait2d value.
    foot = P.segment_inertia("rearfoot") + P.segment_inertia("toe")
    de_leva = 0.0137 * 75 * (0.257 * 0.1482 * 1.74) ** 2
    gait2d = 0.0145 * 75 * (0.475 * 0.152 * 1.74) ** 2
    assert P.foot_axis_length == pytest.approx(0.144, abs=5e-4)
    assert 0.8 * de_leva < foot < 1.3 * de_leva
    assert foot < 0.5 * gait2d


def test_contact_points_cover_the_whole_sole_at_most_25_mm_apart() -> None:
    pts = P.contact_points("rearfoot") + P.contact_points("toe")
    assert pts[0] == 0.0 and pts[-1] == pytest.approx(0.265)
    assert max(np.diff(pts)) <= 0.025 + 1e-12
    assert len(pts) == 13


@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("body_mass", 10.0, "body_mass: 10.0 is outside the allowed range [30, 200]"),
        (
            "contact_spacing",
            0.03,
            "contact_spacing: 0.03 is outside the allowed range [0.005, 0.025]",
        ),
        ("substeps", 0.0, "substeps"),
        ("hip_stiffness", -1.0, "hip_stiffness"),
    ],
)
def test_a_bad_value_is_refused_naming_the_key_and_range(
    key: str, value: float, fragment: str
) -> None:
    with pytest.raises(BodyParameterError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        P.with_values(**{key: value})


def test_unknown_missing_and_unsourced_keys_are_refused(tmp_path: Path) -> None:
    text = (Path(body_params.__file__).parent / "data" / "body.yaml").read_text()
    bad = tmp_path / "b.yaml"
    bad.write_text(text.replace("  friction:", "  frictoin:"))
    with pytest.raises(BodyParameterError, match=r"missing key.*friction"):
        body_params.load(bad)
    bad.write_text(text + "\nextra:\n  wobble: {value: 1.0, unit: '-', source: x}\n")
    with pytest.raises(BodyParameterError, match=r"unknown key.*wobble"):
        body_params.load(bad)
    bad.write_text(text.replace('source: "G2 (pygait2d mu = 1)"', 'source: ""'))
    with pytest.raises(BodyParameterError, match="friction: every number needs a source"):
        body_params.load(bad)


# ---- MJCF -----------------------------------------------------------------------------------
def test_mjcf_has_nine_planar_segments_device_bodies_and_one_sensor_array() -> None:
    m = compile_model(P)
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(m.nbody)}
    assert set(SEGMENTS) <= names
    assert {"device_shank_r", "battery_r", "device_foot_r"} <= names
    assert not any(n.endswith("_l") and n.startswith(("device", "battery")) for n in names)
    assert m.nv == 11 and m.nu == 11
    assert m.nsensordata == len(SENSOR_NAMES)
    for i in range(m.njnt):
        if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE:
            assert abs(m.jnt_axis[i][1]) == 1.0  # every hinge turns about y: planar
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # exo ankle keeps Table I's range, the other ankle its own
    jr = {
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i): np.degrees(m.jnt_range[i])
        for i in range(m.njnt)
    }
    assert jr["ankle_r"] == pytest.approx([-16.0, 27.0])
    assert jr["toe_r"] == pytest.approx([0.0, 90.0])
    assert jr["ankle_l"] == pytest.approx([-30.0, 40.0])


def _export_model(out: Path, setting: str) -> subprocess.CompletedProcess[str]:
    argv = [sys.executable, "-m", "exo_pantoe_sim.body.cli", "model", "--out", str(out)]
    return subprocess.run(
        [*argv, "--set", setting], capture_output=True, text=True, timeout=120, check=False
    )


def test_cli_exports_a_model_mujoco_loads(tmp_path: Path) -> None:
    out = tmp_path / "body.xml"
    r = _export_model(out, "body_mass=80")
    assert r.returncode == 0, r.stderr
    m = mujoco.MjModel.from_xml_path(str(out))
    assert mujoco.mj_getTotalmass(m) == pytest.approx(80.0 + 1.7)
    bad = _export_model(out, "height=3")
    assert (
        bad.returncode == 2 and "height: 3.0 is outside the allowed range [1.2, 2.2]" in bad.stderr
    )


# ---- wearer control, sensing ----------------------------------------------------------------
def test_wearer_torque_is_the_control_law_clipped_to_max_torque_the_exo_ankle_weakened() -> None:
    """strength is the exo-side ankle's capacity alone (the paper's subject's injured ankle):
    its clip is strength x max torque; the control law and every other joint stay healthy."""
    # the trunk balance adds to the stance hips (its own test below); off here
    p = P.with_values(strength=0.5, trunk_balance_stiffness=0.0, trunk_balance_damping=0.0)
    g = _gait(p)
    rng = np.random.default_rng(3)
    g.ff = rng.normal(0.0, 300.0, g.ff.shape)  # large enough that some joints clip
    sim = BodySim(p, g, guide_limit=False)
    scale = np.array([0.5 if j == "ankle_r" else 1.0 for j in WEARER_JOINTS])
    limit = scale * np.array([p[f"{j.rsplit('_', 1)[0]}_max_torque"] for j in WEARER_JOINTS])
    clipped = np.zeros(len(WEARER_JOINTS), dtype=bool)
    for _ in range(20):
        kk = sim.phase_index()
        q, qd = sim.joint_angles().copy(), sim.joint_velocities().copy()
        tau = sim.tick()[sim.sensors.tau].copy()
        want = g.ff[kk] + sim.stiffness * (g.q[kk] - q) + sim.damping * (g.qd[kk] - qd)
        assert tau == pytest.approx(np.clip(want, -limit, limit), abs=1e-9)
        clipped |= np.isclose(np.abs(tau), limit)
    assert clipped[WEARER_JOINTS.index("ankle_r")]  # the weak ankle clipped at half its limit
    assert clipped.sum() >= 2  # and a healthy joint at its full limit


def test_standing_body_weight_reaches_the_sole_sensors() -> None:
    p = P.with_values(
        **{f"{j}_stiffness": 3000.0 for j in ("hip", "knee", "ankle")}, guide_pitch_stiffness=3000.0
    )
    sim = BodySim(p, _standing(p), guide_limit=False)
    sim.kx_speed = 0.0
    sim.table[:, 8] = 0.0
    tr = walk(sim, 800)
    total = tr.grf[-1].sum()
    guide_up = tr.guide[-1, 1]
    assert total + guide_up == pytest.approx(sim.weight, rel=0.02)
    assert total > 0.5 * sim.weight
    heel, forefoot, toe = tr.regions[-1, :3]
    assert heel > 0.0 and forefoot > 0.0
    assert (
        heel + forefoot + toe <= tr.grf[-1, 0] + 1e-9
    )  # regions are inside the sole, not all of it


def test_only_the_heel_region_reads_when_only_the_heel_touches() -> None:
    p = P
    g = _standing(p)
    g.q[:, [2, 6]] = math.radians(-15.0)  # both ankles dorsiflexed: toes up, heels down
    sim = BodySim(p, g, guide_limit=False)
    sim.kx_speed = 0.0
    sim.table[:, 8] = 0.0
    tr = walk(sim, 30)
    heel, forefoot, toe = tr.regions[-1, :3]
    assert heel > 50.0
    assert forefoot == 0.0 and toe == 0.0


def test_stance_hips_balance_the_trunk_shared_by_their_vertical_grf() -> None:
    p = P
    assert p["trunk_balance_stiffness"] > 0.0 and p["trunk_balance_damping"] > 0.0
    g = _standing(p)
    sim = BodySim(p, g, guide_limit=False)
    sim.kx_speed = 0.0
    sim.table[:, 8] = 0.0
    walk(sim, 200)  # settle on both feet
    sim.data.qpos[sim.root_q[2]] += 0.05  # lean forward
    sim.data.qvel[sim.root_d[2]] = 0.2
    sim.mj.mj_forward(sim.model, sim.data)
    sens = sim.data.sensordata
    fr, fl = (sens[a] + sens[b] for a, b in (sim.sensors.grf["r"], sim.sensors.grf["l"]))
    assert fr > 50.0 and fl > 50.0
    err = float(sim.data.qpos[sim.root_q[2]]) - g.guide[sim.phase_index(), 2]
    rate = float(sim.data.qvel[sim.root_d[2]])
    share = float(sim.data.userdata[0])  # the right leg's GRF share the last tick saw
    assert share == pytest.approx(fr / (fr + fl), abs=0.05)
    row = sim.table[sim.phase_index()].copy()
    sim.tick()
    extra = sim.data.ctrl[[0, 4]] - row[[0, 4]]
    want = -(p["trunk_balance_stiffness"] * err + p["trunk_balance_damping"] * rate)
    assert want < -100.0  # a hip extension torque against the forward lean
    assert extra.sum() == pytest.approx(want, rel=1e-9)
    assert extra[0] / extra.sum() == pytest.approx(share, rel=1e-9)
    assert np.array_equal(sim.data.ctrl[[1, 2, 3, 5, 6, 7]], row[[1, 2, 3, 5, 6, 7]])
    # in the air nobody balances: once a tick has seen no foot loaded, no balance torque
    sim.data.qpos[sim.root_q[1]] += 0.2
    sim.mj.mj_forward(sim.model, sim.data)
    sim.tick()
    assert sim.data.userdata[0] == -1.0
    row = sim.table[sim.phase_index()].copy()
    sim.tick()
    assert sim.data.ctrl[0] == pytest.approx(row[0], abs=1e-9)
    assert sim.data.ctrl[4] == pytest.approx(row[4], abs=1e-9)


# ---- run checks -----------------------------------------------------------------------------
def test_a_limp_exo_ankle_without_the_guide_falls_and_the_error_names_cause_and_time() -> None:
    p = P.with_values(
        strength=0.0,
        **{f"guide_{a}_{k}": 0.0 for a in ("x", "z", "pitch") for k in ("stiffness", "damping")},
    )
    sim = BodySim(p, _gait(p))
    with pytest.raises(RunEndedError) as err:
        walk(sim, 5000)
    assert err.value.cause in ("pelvis_low", "trunk_pitch")
    assert 0.05 < err.value.time < 5.0
    assert f"t = {err.value.time:.3f} s" in str(err.value)


def test_a_guide_force_above_half_body_weight_ends_the_run() -> None:
    g = _gait()
    g.guide[:, 1] += 0.3  # 0.3 m above the start height at 2000 N/m = 600 N > 0.5 BW
    sim = BodySim(P, g)
    with pytest.raises(RunEndedError, match="guide_force") as err:
        walk(sim, 100)
    assert err.value.time == pytest.approx(0.001)


def test_a_mujoco_instability_warning_ends_the_run() -> None:
    sim = BodySim(P, _gait(), guide_limit=False)
    sim.data.qvel[sim.dadr[3]] = 1e12
    with pytest.raises(RunEndedError, match="instability"):
        walk(sim, 10)


# ---- state, determinism ---------------------------------------------------------------------
def test_state_restore_continues_bit_for_bit() -> None:
    sim = BodySim(P, _gait(), guide_limit=False)
    walk(sim, 250)
    state = sim.get_state()
    first = walk(sim, 200)
    sim.set_state(state)
    again = walk(sim, 200)
    assert np.array_equal(first.q, again.q) and np.array_equal(first.tau, again.tau)
    assert np.array_equal(first.grf, again.grf) and np.array_equal(first.t, again.t)


def test_two_runs_with_the_same_inputs_are_bit_identical() -> None:
    a = walk(BodySim(P, _gait(), guide_limit=False), 600)
    b = walk(BodySim(P, _gait(), guide_limit=False), 600)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.guide, b.guide)


# ---- reference gait -------------------------------------------------------------------------
def test_reference_gait_file_round_trips() -> None:
    g = _gait()
    g.ff[:, 0] = np.linspace(-1, 1, g.n)
    back = ReferenceGait.from_csv(g.to_csv())
    assert back.n == g.n and back.speed == g.speed
    assert np.allclose(back.q, g.q, rtol=1e-8, atol=1e-12) and np.allclose(back.ff, g.ff, atol=1e-8)
    assert back.start is None
    g.start = np.linspace(-0.3, 0.7, 19)
    back = ReferenceGait.from_csv(g.to_csv())
    assert back.start is not None and np.array_equal(back.start, g.start)  # repr: exact
    with pytest.raises(BodyParameterError, match="start: expected 19"):
        ReferenceGait.from_csv(g.to_csv().replace("# start_state: -0.3 ", "# start_state: "))


def test_a_walk_starts_on_the_gaits_orbit_when_the_gait_carries_its_start_state() -> None:
    g = _gait()
    plain = BodySim(P, g, guide_limit=False)
    assert np.array_equal(plain.joint_angles(), g.q[0])
    g.start = np.concatenate([g.q[0] + 0.01, g.qd[0] - 0.1, [1.2, -0.05, 0.02]])
    sim = BodySim(P, g, guide_limit=False)
    assert np.array_equal(sim.joint_angles(), g.start[:8])
    assert np.array_equal(sim.joint_velocities(), g.start[8:16])
    assert np.array_equal(sim.root()[1], g.start[16:19])
    s = time_scaled(g, 1.3)  # the start's velocities scale with the speed, its angles do not
    assert s.start is not None and np.array_equal(s.start[:8], g.start[:8])
    assert s.start[16] == pytest.approx(1.2 * 1.3 / 1.1)


def test_time_scaled_gait_keeps_the_path_and_scales_the_stride() -> None:
    g = _gait()
    s = time_scaled(g, 1.3)
    assert s.n == round(g.n * 1.1 / 1.3)
    assert s.q.max(axis=0) == pytest.approx(g.q.max(axis=0), abs=2e-3)
    assert np.max(np.abs(s.qd)) == pytest.approx(np.max(np.abs(g.qd)) * 1.3 / 1.1, rel=0.02)
    # the provenance says which gait was retimed when it is named (a search's base: cli.py)
    assert s.provenance["time_scaled"].startswith(f"from the {g.speed} m/s gait by ")
    named = time_scaled(g, 1.3, 1.057, name="reference_gait_1p1mps_s0p25.csv")
    assert named.provenance["time_scaled"].startswith(
        f"from the {g.speed} m/s gait (reference_gait_1p1mps_s0p25.csv) retimed to 1057 ticks"
    )


def test_the_normative_start_is_s1_hip_and_knee_with_both_feet_down_in_double_support() -> None:
    from exo_pantoe_sim.body.reference import _FootKinematics
    from exo_pantoe_sim.gait_data import read_csv

    g = _gait()
    limb = read_csv("normative_gait_lower_limb_bovi2011_adult_natural_1pct.csv")
    k25 = round(0.25 * g.n)  # single support: S1's own hip (minus the pelvis offset) and knee
    assert math.degrees(g.q[k25, 0]) == pytest.approx(limb["hip_flexion_deg"][25] - 9.0, abs=1.5)
    assert math.degrees(g.q[k25, 1]) == pytest.approx(limb["knee_flexion_deg"][25], abs=1.5)
    hip_s1 = np.degrees(g.q[:: g.n // 100, 0][:100]) + 9.0
    grid = np.arange(0, 100) * (g.n // 100) / g.n * 100
    mean = np.interp(grid, limb["gait_cycle_pct"], limb["hip_flexion_deg"])
    sd = np.interp(grid, limb["gait_cycle_pct"], limb["hip_flexion_sd_deg"])
    assert np.all(np.abs(hip_s1 - mean) <= 2 * sd)  # the landing correction stays in S1's band
    fk = _FootKinematics(P)
    for frac in (0.02, 0.52):  # double support: both feet within 3 mm of the ground
        r, l_ = fk.heights(g.q[round(frac * g.n)])
        assert abs(r - l_) < 0.003
    r, l_ = fk.heights(g.q[round(0.25 * g.n)])
    assert l_ - r > 0.03  # single support: the swing foot clears the ground
    assert standing_pelvis_height(P) == pytest.approx(0.245 * 1.74 + 0.246 * 1.74 + 0.083)
    assert "<mujoco" in generate(P)
