"""The validation check's arithmetic (issue 13), on synthetic walks built from S1 itself.

A walk that *is* S1 (GRF, ankle moment and power, hip and knee) must pass every normative row
with the guide idle; scaling one quantity must fail exactly its row. The check of the real
body's walk is `exo-pantoe-sim validate` (docs/wearer.md "Validation").
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body.sim import Trace
from exo_pantoe_sim.body.validation import ANKLE, HIP, KNEE, Result, evaluate, normative
from exo_pantoe_sim.gait_data import REFERENCE_STRIDE_TIME, read_csv

P = body_params.load()
TICK = 0.001


def _s1_walk(strides: int = 22, grf_scale: float = 1.0, guide_x: float = 0.0) -> Trace:
    n = round(REFERENCE_STRIDE_TIME / TICK)
    ticks = strides * n
    t = np.arange(ticks, dtype=np.float64) * TICK
    phase = (np.arange(ticks) % n) / n * 100.0
    s1 = read_csv("normative_gait_bovi2011_adult_natural_1pct.csv")
    limb = read_csv("normative_gait_lower_limb_bovi2011_adult_natural_1pct.csv")
    pct = s1["gait_cycle_pct"]
    mass, weight = P["body_mass"], P["body_mass"] * P["gravity"]
    grf = np.zeros((ticks, 2))
    grf[:, 0] = grf_scale * np.interp(phase, pct, s1["vertical_grf_bw"]) * weight
    q = np.zeros((ticks, 8))
    qd = np.zeros((ticks, 8))
    tau = np.zeros((ticks, 8))
    q[:, HIP] = np.radians(
        np.interp(phase, pct, limb["hip_flexion_deg"]) - P["pelvis_tilt_offset_deg"]
    )
    q[:, KNEE] = np.radians(np.interp(phase, pct, limb["knee_flexion_deg"]))
    m = np.interp(phase, pct, s1["ankle_moment_nm_per_kg"]) * mass
    pw = np.interp(phase, pct, s1["ankle_power_w_per_kg"]) * mass
    tau[:, ANKLE] = m
    big = np.abs(m) > 0.02 * mass
    qd[big, ANKLE] = pw[big] / m[big]
    root_q = np.zeros((ticks, 3))
    root_q[:, 0] = 1.2 * t
    root_qd = np.zeros((ticks, 3))
    root_qd[:, 0] = 1.2
    guide = np.zeros((ticks, 3))
    guide[:, 0] = guide_x
    return Trace(t, phase, q, qd, tau, root_q, root_qd, guide, grf, np.zeros((ticks, 6)))


def test_s1_itself_passes_every_row() -> None:
    r = evaluate(_s1_walk(), P, TICK)
    failed = [row.name for row in r.rows if not row.ok]
    assert failed == []
    by = {row.name.split(" /")[0]: row.value for row in r.rows}
    assert by["GRF 1st peak"] == pytest.approx(1.0, abs=0.01)
    assert r.rows[3].value == pytest.approx(0.63, abs=0.01)  # stance fraction
    assert r.rows[4].value < 0.02  # ankle moment RMS error vs itself
    assert r.mean_speed == pytest.approx(1.2, rel=1e-6)
    assert r.strides == 17


def test_s1_ankle_work_is_integrated_from_its_power_curve() -> None:
    nrm = normative()
    assert nrm.ankle_work_pos == pytest.approx(0.37, abs=0.01)  # normative_gait.md: +0.37 J/kg
    assert nrm.ankle_work_neg == pytest.approx(-0.12, abs=0.01)


def test_a_grf_40_percent_high_fails_the_grf_rows_only() -> None:
    r = evaluate(_s1_walk(grf_scale=1.4), P, TICK)  # peaks 1.48 and 1.60 BW
    failed = {row.name.split(" ")[0] + " " + row.name.split(" ")[1] for row in r.rows if not row.ok}
    assert failed == {"GRF 1st", "GRF 2nd", "GRF maximum,"}


def test_a_pulling_guide_fails_the_guide_work_rows() -> None:
    r = evaluate(_s1_walk(guide_x=30.0), P, TICK)  # 30 N x 1.2 m/s = 36 W of guide power
    names = [row.name for row in r.rows if not row.ok]
    assert any("net work" in n for n in names) and any("|power|" in n for n in names)


def test_too_few_strides_is_refused() -> None:
    with pytest.raises(ValueError, match="need 20"):
        evaluate(_s1_walk(strides=10), P, TICK)


# the rows the shipped gait passes today (docs/wearer.md, "Validation"): a change that loses one
# fails here; one that wins a row must add it. Since the trajectory optimisation
# (body/optimise_gait.py) every row passes at 1.1 m/s.
PASSING_ROWS = {
    "GRF 1st peak",
    "GRF 2nd peak",
    "GRF maximum, any tick",
    "stance fraction (mean)",
    "ankle moment RMS error vs S1",
    "ankle moment peak",
    "ankle positive work",
    "ankle negative work",
    "hip angle: max excess over S1 mean +- 2 SD",
    "knee angle: max excess over S1 mean +- 2 SD",
    "guide |net work| / joint positive work",
    "guide integral |power| / joint positive work",
    "guide pitch torque RMS",
}


@pytest.fixture(scope="module")
def shipped_walk() -> tuple[Trace, Result]:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    gait = reference.load(1.1)
    assert gait.speed == 1.1 and gait.n == 1149
    trace = walk(BodySim(P, gait), int(21 * gait.n * 1.1))
    return trace, evaluate(trace, P, TICK)


def test_the_shipped_gait_walks_21_strides_and_the_table_is_computed_bit_identically(
    shipped_walk: tuple[Trace, Result],
) -> None:
    # The check does not pass yet (docs/wearer.md lists the failing rows): this guards that the
    # shipped gait still walks the validation's strides without a run-ending check, that the
    # rows passing today still pass (and no others), and that a rerun is bit-identical.
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    trace, result = shipped_walk
    assert len(result.rows) == 13 and result.strides == 17
    assert all(np.isfinite(r.value) for r in result.rows)
    assert result.mean_speed == pytest.approx(1.1, abs=0.01)
    passing = {r.name.split(" / S1")[0] for r in result.rows if r.ok}
    assert passing == PASSING_ROWS
    # the run's refusal of a Fig. 11 study on the body follows this verdict (issue 14)
    from exo_pantoe_control.orchestrate import DYNAMIC_STUDY_READY

    assert result.ok == DYNAMIC_STUDY_READY
    again = walk(BodySim(P, reference.load(1.1)), 2000)
    assert np.array_equal(again.q, trace.q[:2000]) and np.array_equal(again.grf, trace.grf[:2000])


def test_the_table_does_not_depend_on_the_start_state(shipped_walk: tuple[Trace, Result]) -> None:
    # The walk about a given gait is an attracting orbit: a start 0.05 m/s faster with joint
    # velocities 5 % higher changes no row's verdict, no ratio or N m/kg value by more than 0.02
    # (measured on the optimised gait: 0.003; pitch torque 0.015 N m) and the hip and knee
    # excess by less than 0.15 deg (measured: 0.071, 0.051 deg; the learning search's gait:
    # 0.006 on every row). So the fragility docs/wearer.md describes is in the search.
    import copy

    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    gait = copy.copy(reference.load(1.1))
    assert gait.start is not None
    start = gait.start.copy()
    start[8:16] *= 1.05
    start[16] += 0.05
    gait.start = start
    kicked = evaluate(walk(BodySim(P, gait), int(21 * gait.n * 1.1)), P, TICK)
    _, result = shipped_walk
    for a, b in zip(kicked.rows, result.rows, strict=True):
        assert a.ok == b.ok, a.name
        assert a.value == pytest.approx(b.value, abs=0.15 if a.unit == "deg" else 0.02), a.name


def test_the_shipped_gait_is_rebuilt_from_its_base_and_decision_vector_bit_for_bit() -> None:
    # docs/wearer.md: the shipped file is the trajectory optimisation's correction of the
    # learning search's gait (`exo-pantoe-sim find-gait` with the Settings defaults, from the
    # packaged data and body file); its header stores the decision vector, so the file is
    # rebuilt here without the 14-minute search (`find-gait --optimise --generations 200`)
    from importlib import resources

    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.find_gait import Settings, find
    from exo_pantoe_sim.body.optimise_gait import Layout, decision_vector, rebuild

    shipped = (
        resources.files("exo_pantoe_sim.body")
        .joinpath("data", "reference_gait_1p1mps.csv")
        .read_text()
    )
    gait = reference.ReferenceGait.from_csv(shipped)
    assert gait.provenance["source"].startswith("optimise_gait")
    assert "CMA-ES" in gait.provenance["optimiser"] and "seed=1" in gait.provenance["optimiser"]
    assert decision_vector(gait).shape == (Layout().size,)
    assert "strides=14" in gait.provenance["base_settings"]
    base = find(P, 1.1, 1.149, settings=Settings(), log=lambda _: None)
    assert rebuild(base, gait) == shipped


def test_settle_strides_walk_each_new_gait_before_it_is_learned_from() -> None:
    # with settle strides the stride learned from is walked on the new gait's orbit, not right
    # after the change: the learned feedforward differs, the log still names each learning
    # stride once (stride 0 is the warmup) and the walk still ends on phase 0 (a start state)
    from exo_pantoe_sim.body.find_gait import Settings, find

    lines: list[str] = []
    settled = find(P, 1.1, 1.149, settings=Settings(strides=3, settle=2), log=lines.append)
    plain = find(P, 1.1, 1.149, settings=Settings(strides=3), log=lambda _: None)
    assert [line.split(":")[0] for line in lines] == ["stride 1", "stride 2"]
    assert settled.start is not None and plain.start is not None
    assert not np.allclose(settled.ff, plain.ff)
    assert not np.allclose(settled.start, plain.start)
    assert "settle=2" in settled.provenance["settings"]


def test_find_gait_cli_passes_settle_and_refuses_a_negative_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.cli import main

    out = tmp_path / "g.csv"
    assert main(["find-gait", "--out", str(out), "--strides", "2", "--settle", "-1"]) == 2
    assert "--settle -1: must be >= 0" in capsys.readouterr().err and not out.exists()
    assert main(["find-gait", "--out", str(out), "--strides", "2", "--settle", "1"]) == 0
    gait = reference.load(path=out)
    assert "strides=2" in gait.provenance["settings"]
    assert "settle=1" in gait.provenance["settings"]


# the rows the shipped 0.9 m/s gait passes (docs/wearer.md, "0.9 m/s"): its own gait, the
# 1.1 m/s gait retimed to the speed model's 1.270 s stride and trajectory-optimised there
PASSING_ROWS_0P9 = PASSING_ROWS


# the rows the shipped 1.3 m/s gait passes (docs/wearer.md): its own gait, the 1.1 m/s gait
# retimed to the speed model's 1.057 s stride and trajectory-optimised there
PASSING_ROWS_1P3 = PASSING_ROWS - {"ankle moment RMS error vs S1"}


# The other speeds' gaits: the 1.1 m/s gait retimed to the speed model's stride there and
# trajectory-optimised (`exo-pantoe-sim find-gait --optimise --base-speed 1.1 --speed V
# --stride-time T --generations G`: 0.9 m/s 200 generations, about 18 min; 1.3 m/s 300, about
# 23 min), with the rows each passes (docs/wearer.md)
OTHER_SPEEDS = [
    pytest.param(0.9, 1.270, "reference_gait_0p9mps.csv", PASSING_ROWS_0P9, id="0.9"),
    pytest.param(1.3, 1.057, "reference_gait_1p3mps.csv", PASSING_ROWS_1P3, id="1.3"),
]


@pytest.mark.parametrize(("speed", "stride_time", "name", "rows"), OTHER_SPEEDS)
def test_the_shipped_gait_walks_21_strides_with_its_rows(
    speed: float, stride_time: float, name: str, rows: set[str]
) -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    gait = reference.load(speed)
    assert gait.speed == speed and gait.n == round(stride_time / TICK)
    assert "optimise_gait" in gait.provenance["source"]
    result = evaluate(walk(BodySim(P, gait), int(21 * gait.n * 1.1)), P, TICK)
    assert result.mean_speed == pytest.approx(speed, abs=0.01)
    assert {r.name.split(" / S1")[0] for r in result.rows if r.ok} == rows


@pytest.mark.parametrize(("speed", "stride_time", "name", "rows"), OTHER_SPEEDS)
def test_the_shipped_gait_is_rebuilt_from_the_1p1_gait_bit_for_bit(
    speed: float, stride_time: float, name: str, rows: set[str]
) -> None:
    # rebuilt from the stored decision vector, without the search
    from importlib import resources

    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.optimise_gait import rebuild

    shipped = resources.files("exo_pantoe_sim.body").joinpath("data", name).read_text()
    base = reference.time_scaled(reference.load(1.1), speed, stride_time)
    assert rebuild(base, reference.ReferenceGait.from_csv(shipped)) == shipped


def test_the_stepped_search_still_finds_the_earlier_0p9_gait_bit_for_bit() -> None:
    # `exo-pantoe-sim find-gait --stepped --ff-gain 0.5 --speed 0.9 --stride-time 1.270`: the
    # 0.9 m/s gait shipped before the trajectory optimisation (13 of 14 rows; docs/wearer.md),
    # held by the SHA-256 of that file (git history has it)
    import hashlib

    from exo_pantoe_sim.body.find_gait import Settings, StepSettings, find_stepped

    found = find_stepped(
        P, 0.9, 1.270, settings=Settings(ff_gain=0.5), steps=StepSettings(), log=lambda _: None
    )
    digest = hashlib.sha256(found.to_csv().encode()).hexdigest()
    assert digest == "8535c559c18e8eae8da336d1b7316c6d0f60d3182c8f0124647c57d3ccd9d03d"


# The rigid plate's own 1.1 m/s gait (docs/wearer.md, "Rigid plate"): the shipped 1.1 m/s gait
# trajectory-optimised again with the body on the rigid plate, the same objective (S1's rows on
# strides 4-7) and search settings (`exo-pantoe-sim find-gait --optimise --base-speed 1.1
# --foot-case rigid_plate --generations 200`, 29 min at load 3-9), and the rows it passes on
# that foot: 9 of 13 (the welded plate's push-off is short of S1's: GRF 2nd peak 0.836, and
# its ankle moment peak 1.528 N m/kg, RMS error 0.271 N m/kg; guide pitch torque 11.8 N m)
RIGID_PLATE_GAIT = "reference_gait_1p1mps_rigid_plate.csv"
PASSING_ROWS_RIGID_PLATE = PASSING_ROWS - {
    "GRF 2nd peak",
    "ankle moment RMS error vs S1",
    "ankle moment peak",
    "guide pitch torque RMS",
}


def _rebuilt_from_the_1p1_gait(name: str) -> tuple[Any, Any, Any]:
    """A shipped search's gait file, checked to be rebuilt bit for bit from the shipped 1.1 m/s
    gait and its stored decision vector; returns (that gait, the 1.1 base, the stored point)."""
    from importlib import resources

    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.optimise_gait import apply, canonical, decision_vector, rebuild

    shipped = resources.files("exo_pantoe_sim.body").joinpath("data", name).read_text()
    gait = reference.ReferenceGait.from_csv(shipped)
    base = reference.load(1.1)
    assert gait.provenance["base_decision_vector"] == base.provenance["decision_vector"]
    assert rebuild(base, gait) == shipped
    return gait, base, apply(canonical(base), decision_vector(gait))


def test_the_rigid_plate_gait_is_rebuilt_from_the_1p1_gait_bit_for_bit() -> None:
    from exo_pantoe_sim.body.optimise_gait import Objective, score

    gait, base, point = _rebuilt_from_the_1p1_gait(RIGID_PLATE_GAIT)
    assert gait.provenance["foot_case"].startswith("rigid_plate")
    assert "generations=200, seed=1" in gait.provenance["optimiser"]
    # the objective the header records is the rigid plate's walk of the stored point
    rigid = score(P, point, Objective(foot_case="rigid_plate"))
    assert rigid == float(gait.provenance["best_objective"])
    assert score(P, base, Objective(foot_case="rigid_plate")) >= 1e6  # its base falls there


def test_the_rigid_plate_gait_is_the_foot_cases_own_and_no_other_cases() -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.errors import BodyParameterError

    shared = reference.load(1.1)
    rigid = reference.load(1.1, foot_case="rigid_plate")
    assert "foot_case" in rigid.provenance and not np.array_equal(rigid.q, shared.q)
    for case in ("active_toe", "passive_toe"):
        assert np.array_equal(reference.load(1.1, foot_case=case).q, shared.q)
    # no rigid-plate gait of its own at 0.9 m/s: that speed's shipped gait
    assert np.array_equal(reference.load(0.9, foot_case="rigid_plate").q, reference.load(0.9).q)
    with pytest.raises(BodyParameterError, match="foot_case: 'flat' is not one of"):
        reference.load(1.1, foot_case="flat")


def test_the_rigid_plate_gait_walks_21_strides_on_the_rigid_plate_with_its_rows() -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    gait = reference.load(1.1, foot_case="rigid_plate")
    trace = walk(BodySim(P, gait, foot_case="rigid_plate"), int(21 * gait.n * 1.1))
    result = evaluate(trace, P, TICK)
    assert result.mean_speed == pytest.approx(1.1, abs=0.01)
    assert {r.name.split(" / S1")[0] for r in result.rows if r.ok} == PASSING_ROWS_RIGID_PLATE


def test_a_strength_without_its_own_gait_walks_the_speeds_and_the_plate_its_own() -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.errors import BodyParameterError

    shared = reference.load(1.1)
    rigid = reference.load(1.1, foot_case="rigid_plate")
    for strength in (0.5, 1.5, 0.0):
        for case in (None, "passive_toe", "active_toe"):
            assert (
                reference.load(1.1, foot_case=case, strength=strength).to_csv() == shared.to_csv()
            )
    # the rigid plate walks its own gait at every strength (docs/wearer.md "Rigid plate")
    for strength in (0.25, 0.5, 1.0):
        assert reference.load(1.1, foot_case="rigid_plate", strength=strength).to_csv() == (
            rigid.to_csv()
        )
    for speed in (0.9, 1.3):  # their gaits at 0.25: WEAK_SPEED_GAITS below
        assert reference.load(speed, strength=0.5).to_csv() == reference.load(speed).to_csv()
    assert reference.strength_tag(0.25) == "s0p25" and reference.strength_tag(1) == "s1p0"
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(BodyParameterError, match=r"strength: .* must be a finite value >= 0"):
            reference.load(1.1, strength=bad)


def test_a_strengths_own_gait_is_the_hinged_feets_at_that_strength_only(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the lookup itself, on a package data folder with one, the 0.9 m/s gait standing in for a
    # 1.1 m/s gait trained at strength 0.25 (the shipped one: the tests below)
    from importlib import resources

    from exo_pantoe_sim.body import errors, reference

    shipped = resources.files("exo_pantoe_sim.body").joinpath("data")
    data = tmp_path / "data"
    data.mkdir()
    for name in ("reference_gait_1p1mps.csv", RIGID_PLATE_GAIT, "reference_gait_0p9mps.csv"):
        (data / name).write_text(shipped.joinpath(name).read_text())
    (data / "reference_gait_1p1mps_s0p25.csv").write_text(
        shipped.joinpath("reference_gait_0p9mps.csv").read_text()
    )
    monkeypatch.setattr(reference.resources, "files", lambda package: tmp_path)
    weak = reference.load(0.9).to_csv()
    for case in (None, "passive_toe", "active_toe"):
        assert reference.load(1.1, foot_case=case, strength=0.25).to_csv() == weak
        assert reference.load(1.1, foot_case=case, strength=0.26).to_csv() != weak
        assert reference.load(1.1, foot_case=case).to_csv() != weak
    rigid = (data / RIGID_PLATE_GAIT).read_text()
    assert reference.load(1.1, foot_case="rigid_plate", strength=0.25).to_csv() == (
        reference.ReferenceGait.from_csv(rigid).to_csv()
    )
    assert reference.shipped_name(1.1, "rigid_plate", 0.25) == RIGID_PLATE_GAIT
    # a foot's own gait trained at one strength (the 1.3 m/s gait standing in for it) is that
    # foot's at that strength only, before its full-strength own gait; no other foot takes it
    (data / "reference_gait_1p1mps_rigid_plate_s0p25.csv").write_text(
        shipped.joinpath("reference_gait_1p3mps.csv").read_text()
    )
    own_weak = reference.ReferenceGait.from_csv(
        shipped.joinpath("reference_gait_1p3mps.csv").read_text()
    )
    assert (
        reference.shipped_name(1.1, "rigid_plate", 0.25)
        == "reference_gait_1p1mps_rigid_plate_s0p25.csv"
    )
    assert reference.load(1.1, foot_case="rigid_plate", strength=0.25).to_csv() == own_weak.to_csv()
    assert reference.shipped_name(1.1, "rigid_plate", 0.5) == RIGID_PLATE_GAIT
    assert reference.shipped_name(1.1, "rigid_plate") == RIGID_PLATE_GAIT
    for case in (None, "passive_toe", "active_toe"):
        assert reference.shipped_name(1.1, case, 0.25) == "reference_gait_1p1mps_s0p25.csv"
        assert reference.shipped_name(1.1, case) == "reference_gait_1p1mps.csv"
    with pytest.raises(errors.BodyParameterError, match=r"no shipped reference gait for 1.7 m/s"):
        reference.shipped_name(1.7, "rigid_plate", 0.25)


# The weak ankle's own 1.1 m/s gait (docs/wearer.md "A weak ankle's own gait"): the shipped
# 1.1 m/s gait trajectory-optimised on the body with strength 0.25 (the exo ankle's capacity
# 45 N m), warm-started from a 120-generation search on the same base, on a 21-stride walk
# with a 6.75 rad/s exo-ankle speed cutoff (the device's 8 rad/s less the measured bare-vs-
# stack gap), 150 generations, then 60 more warm-started from that. It passes the rows a
# 45 N m ankle can (the ankle moment rows cannot: S1's peak is 1.1-1.5 N m/kg, the weak
# ankle's at most 0.6), and the whole stack walks it (tests/sim/test_dynamic_wearer.py).
WEAK_GAIT = "reference_gait_1p1mps_s0p25.csv"
PASSING_ROWS_WEAK = {
    "GRF maximum, any tick",
    "stance fraction (mean)",
    "ankle positive work",
    "hip angle: max excess over S1 mean +- 2 SD",
}
WEAK = P.with_values(strength=0.25)


def test_the_weak_ankle_gait_is_rebuilt_from_the_1p1_gait_bit_for_bit() -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.optimise_gait import Objective, score

    gait, base, point = _rebuilt_from_the_1p1_gait(WEAK_GAIT)
    assert gait.provenance["body"].endswith("with overrides: strength=0.25")
    assert gait.provenance["speed_cutoff"].startswith("6.75 rad/s")
    assert gait.provenance["objective"].startswith("Objective(walk_strides=21, first=4, last=7)")
    assert gait.provenance["start"].startswith("warm start from the decision vector")
    assert "generations=60, seed=1, sigma0=0.2" in gait.provenance["optimiser"]
    # the objective the header records is the weak body's 21-stride walk of the stored point:
    # finished (the exo ankle below the cutoff throughout) and scored to the recorded best
    objective = Objective(walk_strides=21, speed_cutoff=6.75)
    assert score(WEAK, point, objective) == float(gait.provenance["best_objective"]) < 1e6
    assert score(WEAK, base, objective) >= 1e6  # the shared gait falls on the weak body
    for case in (None, "passive_toe", "active_toe"):
        assert reference.load(1.1, foot_case=case, strength=0.25).to_csv() == gait.to_csv()


def test_the_weak_ankle_gait_walks_21_strides_on_the_weak_body_with_its_rows() -> None:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.sim import BodySim, walk

    gait = reference.load(1.1, strength=0.25)
    trace = walk(BodySim(WEAK, gait), int(21 * gait.n * 1.1))
    result = evaluate(trace, WEAK, TICK)
    assert result.mean_speed == pytest.approx(1.1, abs=0.01)
    assert {r.name.split(" / S1")[0] for r in result.rows if r.ok} == PASSING_ROWS_WEAK
    assert float(np.abs(trace.qd[:, ANKLE]).max()) < 6.75  # the cutoff, over every stride
    # the ankle at its 45 N m cap (plantarflexion is positive torque: docs/conventions.md)
    assert float(trace.tau[:, ANKLE].max()) == pytest.approx(45.0)


# The weak ankle's gaits at 0.9 and 1.3 m/s (docs/wearer.md "A weak ankle's own gait"): each
# the 1.1 m/s gait that foot walks at strength 0.25 (the hinged feet's s0p25 gait, the rigid
# plate's own), retimed to the speed model's stride (`--base-speed 1.1`) and optimised on the
# 45 N m body, on a 13-stride walk with the 6.75 rad/s cutoff (the stack walks 20 on them).
# (file, speed, stride time, foot case)
WEAK_SPEED_GAITS = [
    ("reference_gait_0p9mps_s0p25.csv", 0.9, 1.270, "active_toe"),
    ("reference_gait_0p9mps_rigid_plate_s0p25.csv", 0.9, 1.270, "rigid_plate"),
    ("reference_gait_1p3mps_s0p25.csv", 1.3, 1.057, "active_toe"),
    ("reference_gait_1p3mps_rigid_plate_s0p25.csv", 1.3, 1.057, "rigid_plate"),
]


@pytest.mark.parametrize(("name", "speed", "stride_time", "foot_case"), WEAK_SPEED_GAITS)
def test_a_weak_ankle_gait_at_another_speed_is_rebuilt_and_rescored_bit_for_bit(
    name: str, speed: float, stride_time: float, foot_case: str
) -> None:
    from importlib import resources

    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.optimise_gait import (
        Objective,
        apply,
        canonical,
        decision_vector,
        rebuild,
        score,
    )

    shipped = resources.files("exo_pantoe_sim.body").joinpath("data", name).read_text()
    gait = reference.ReferenceGait.from_csv(shipped)
    source = reference.shipped_name(1.1, foot_case, 0.25)
    start = reference.load(1.1, foot_case=foot_case, strength=0.25)
    base = reference.time_scaled(start, speed, stride_time, name=source)
    assert gait.provenance["base_time_scaled"] == base.provenance["time_scaled"]
    assert gait.provenance["base_decision_vector"] == start.provenance["decision_vector"]
    assert rebuild(base, gait) == shipped
    assert gait.provenance["body"].endswith("with overrides: strength=0.25")
    objective = Objective(walk_strides=13, foot_case=foot_case, speed_cutoff=6.75)
    point = apply(canonical(base), decision_vector(gait))
    assert score(WEAK, point, objective) == float(gait.provenance["best_objective"]) < 1e6
    # the gait this foot walks at this speed and strength, and at no other strength
    assert reference.shipped_name(speed, foot_case, 0.25) == name
    assert reference.shipped_name(speed, foot_case, 1.0) != name
