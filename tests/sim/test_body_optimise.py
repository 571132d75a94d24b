"""The trajectory optimisation of the body's reference gait (body/optimise_gait.py).

The optimiser on functions whose minimum is known, the decision vector's corrections on the
reference arrays, and one short search on the body that must lower its objective. The full
search and the shipped gait it made: tests/sim/test_body_validation.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body import reference
from exo_pantoe_sim.body.errors import BodyParameterError
from exo_pantoe_sim.body.mjcf import WEARER_JOINTS
from exo_pantoe_sim.body.optimise_gait import (
    CmaResult,
    Layout,
    Objective,
    Search,
    apply,
    cma_es,
    decision_vector,
    optimise,
    provenance,
    score,
)

P = body_params.load()


def _ellipsoid(xs: np.ndarray) -> np.ndarray:
    scale = 10.0 ** np.arange(xs.shape[1])  # condition number 1e10 over 6 axes
    return np.sum(scale * (xs - 1.0) ** 2, axis=1)


def test_cma_es_finds_an_ill_conditioned_minimum_and_is_seeded() -> None:
    x0 = np.zeros(6)
    a = cma_es(_ellipsoid, x0, 0.5, generations=350, seed=3, log=lambda _: None)
    b = cma_es(_ellipsoid, x0, 0.5, generations=350, seed=3, log=lambda _: None)
    c = cma_es(_ellipsoid, x0, 0.5, generations=5, seed=4, log=lambda _: None)
    assert a.value < 1e-8 and np.allclose(a.x, 1.0, atol=1e-4)
    assert a.value == b.value and np.array_equal(a.x, b.x)  # same seed, same search
    assert not np.array_equal(c.x, a.x)
    assert a.history[0] == pytest.approx(float(_ellipsoid(x0[None, :])[0]))
    assert all(h1 <= h0 for h0, h1 in zip(a.history, a.history[1:], strict=False))
    assert a.evaluations == 1 + 350 * (4 + int(3 * math.log(6)))


@pytest.fixture(scope="module")
def base() -> reference.ReferenceGait:
    # the shipped 1.1 m/s gait's base: the learning search's gait (about 6 s)
    from exo_pantoe_sim.body.find_gait import Settings, find

    return find(P, 1.1, 1.149, settings=Settings(), log=lambda _: None)


def test_a_zero_decision_vector_is_the_base_gait(base: reference.ReferenceGait) -> None:
    g = apply(base, np.zeros(Layout().size))
    assert np.allclose(g.q, base.q, atol=1e-12) and np.allclose(g.qd, base.qd, atol=1e-9)
    assert np.allclose(g.ff, base.ff, atol=1e-9) and np.array_equal(g.guide, base.guide)
    assert g.start is not None and base.start is not None
    assert np.array_equal(g.start, base.start)


def test_a_knee_coefficient_moves_both_knees_half_a_stride_apart(
    base: reference.ReferenceGait,
) -> None:
    layout = Layout(warp=False)
    x = np.zeros(layout.size)
    m = layout.per_channel
    x[m + 1] = 1.0  # the knee's cos(2 pi phi) term: +2 deg at the leg's heel strike
    g = apply(base, x, layout)
    kr, kl = WEARER_JOINTS.index("knee_r"), WEARER_JOINTS.index("knee_l")
    dr, dl = g.q[:, kr] - base.q[:, kr], g.q[:, kl] - base.q[:, kl]
    half = base.n // 2
    assert dr[0] == pytest.approx(math.radians(2.0)) and dr[half] == pytest.approx(
        -math.radians(2.0), abs=1e-4
    )
    assert np.allclose(np.roll(dl, -((base.n + 1) // 2)), dr, atol=1e-4)  # the left leg later
    # the velocity correction is the angle correction's derivative
    dv = (np.roll(dr, -1) - np.roll(dr, 1)) / (2 * base.tick)
    assert np.allclose(g.qd[:, kr] - base.qd[:, kr], dv, atol=1e-4)
    others = [i for i in range(8) if i not in (kr, kl)]
    assert np.array_equal(g.q[:, others], base.q[:, others])


def test_the_exo_ankle_term_acts_on_the_exo_leg_only_and_bad_vectors_are_refused(
    base: reference.ReferenceGait,
) -> None:
    layout = Layout()
    x = np.zeros(layout.size)
    x[6 * layout.per_channel] = 1.0  # the exo ankle's constant feedforward term
    g = apply(base, x, layout)
    diff = g.ff - base.ff
    assert np.allclose(diff[:, WEARER_JOINTS.index("ankle_r")], layout.ff_unit)
    assert np.allclose(np.delete(diff, WEARER_JOINTS.index("ankle_r"), axis=1), 0.0)
    with pytest.raises(BodyParameterError, match="expected 38 finite values"):
        apply(base, np.zeros(5))
    folding = np.zeros(layout.size)
    folding[-1] = 20.0  # a warp's slope 1 - 2 pi 0.2 < 0: the cycle runs backwards
    with pytest.raises(BodyParameterError, match="folds the cycle"):
        apply(base, folding)
    with pytest.raises(BodyParameterError, match="no decision_vector"):
        decision_vector(base)


def test_an_ended_walk_costs_more_than_any_walk_that_finishes(
    base: reference.ReferenceGait,
) -> None:
    short = Objective(walk_strides=6, first=3, last=4)
    ok = score(P, base, short)
    layout = Layout()
    x = np.zeros(layout.size)
    x[layout.per_channel] = 15.0  # knees 30 deg more flexed throughout: the body sinks
    fallen = score(P, apply(base, x, layout), short)
    assert 0.0 < ok < 1e5
    assert fallen >= 1e6


def test_a_short_search_lowers_the_objective(base: reference.ReferenceGait) -> None:
    short = Objective(walk_strides=6, first=3, last=4)
    lines: list[str] = []
    gait, res = optimise(
        P,
        base,
        search=Search(generations=1, seed=1, popsize=6, workers=2),
        objective=short,
        log=lines.append,
    )
    assert res.evaluations == 7 and len(lines) == 2
    assert res.value < res.history[0]  # the best of 6 beats the base
    assert score(P, gait, short) == res.value  # the gait written is the point scored
    assert np.array_equal(decision_vector(gait), res.x)
    assert gait.provenance["evaluations"] == "7"
    assert "CMA-ES" in gait.provenance["optimiser"] and "seed=1" in gait.provenance["optimiser"]


def test_the_objective_walks_its_foot_case_and_the_header_names_any_but_the_default(
    base: reference.ReferenceGait,
) -> None:
    short = Objective(walk_strides=6, first=3, last=4)
    rigid = Objective(walk_strides=6, first=3, last=4, foot_case="rigid_plate")
    assert score(P, base, rigid) != score(P, base, short)  # a different body walked
    with pytest.raises(BodyParameterError, match="objective foot_case: 'flat'"):
        Objective(foot_case="flat")
    res = CmaResult(np.zeros(Layout().size), 1.0, 1, [1.0])
    default = provenance(base, res, Search(), Layout(), Objective())
    assert "foot_case" not in default
    # a default search writes the header it wrote before foot cases existed: the shipped gait's
    shipped = reference.load(1.1)
    assert list(default) == list(shipped.provenance)
    assert default["objective"] == shipped.provenance["objective"]
    named = provenance(base, res, Search(), Layout(), Objective(foot_case="rigid_plate"))
    assert named["foot_case"].startswith("rigid_plate:")
    assert [k for k in named if k != "foot_case"] == list(default)


def test_the_header_records_the_bodys_overridden_values(base: reference.ReferenceGait) -> None:
    # a weak ankle's gait (docs/wearer.md "A weak ankle's own gait") was trained on a body with
    # `--set strength=0.25`: its header says so; the packaged body's header is as before
    res = CmaResult(np.zeros(Layout().size), 1.0, 1, [1.0])
    default = provenance(base, res, Search(), Layout(), Objective(), p=P)
    assert default == provenance(base, res, Search(), Layout(), Objective())
    assert default["body"] == reference.load(1.1).provenance["body"]
    weak = provenance(base, res, Search(), Layout(), Objective(), p=P.with_values(strength=0.25))
    assert weak["body"] == "the packaged body.yaml of this commit with overrides: strength=0.25"
    assert list(weak) == list(default)


def test_a_warm_start_resumes_from_a_gait_files_decision_vector(
    base: reference.ReferenceGait,
) -> None:
    # 0 generations from the shipped 1.1 gait (its base is this learning search's gait): the
    # stored point scores to the stored best objective and the gait is the file's, bit for bit
    shipped = reference.load(1.1)
    gait, res = optimise(
        P, base, search=Search(generations=0, workers=1), start=shipped, log=lambda _: None
    )
    assert res.evaluations == 1
    assert res.value == float(shipped.provenance["best_objective"])
    assert np.array_equal(res.x, decision_vector(shipped))

    def rows(g: reference.ReferenceGait) -> list[str]:  # the file's table, as written
        return [line for line in g.to_csv().splitlines() if not line.startswith("#")]

    assert rows(gait) == rows(shipped)
    assert gait.provenance["start"].startswith("warm start from the decision vector")
    assert shipped.provenance["best_objective"] in gait.provenance["start"]
    # another search's base is refused: the rigid plate's gait corrected the shipped gait
    with pytest.raises(BodyParameterError, match="is not this search's base"):
        optimise(
            P,
            base,
            search=Search(generations=0, workers=1),
            start=reference.load(1.1, foot_case="rigid_plate"),
            log=lambda _: None,
        )
    with pytest.raises(BodyParameterError, match="decision layout"):
        optimise(
            P,
            base,
            search=Search(generations=0, workers=1),
            layout=Layout(harmonics=1),
            start=shipped,
            log=lambda _: None,
        )


def test_a_speed_cutoff_ends_the_walk_where_the_exo_ankle_passes_it(
    base: reference.ReferenceGait,
) -> None:
    from exo_pantoe_sim.body import validation
    from exo_pantoe_sim.body.sim import BodySim, walk

    short = Objective(walk_strides=6, first=3, last=4)
    ticks = short.walk_strides * base.n
    speed = np.abs(walk(BodySim(P, base), ticks).qd[:, validation.ANKLE])
    peak = float(speed.max())
    above = Objective(walk_strides=6, first=3, last=4, speed_cutoff=peak + 0.01)
    below = Objective(walk_strides=6, first=3, last=4, speed_cutoff=peak - 0.01)
    ok = score(P, base, short)
    assert score(P, base, above) == ok < 1e5  # never passed: the objective as without one
    first = int(np.flatnonzero(speed > peak - 0.01)[0])
    assert score(P, base, below) == 1e6 * (2.0 - first / ticks) > 1e6
    # a walk that passes the cutoff and falls later ends at the cutoff: the device latches
    # first (the weak body falls on the shared gait, docs/fig11.md)
    weak = P.with_values(strength=0.25)
    fall = walk(BodySim(weak, base), ticks, raise_on_end=False)
    assert fall.ended is not None
    fell = fall.t.shape[0]
    early = np.abs(fall.qd[: fell // 2, validation.ANKLE])
    cut = min(float(early.max()) - 0.01, 8.0)
    crossed = int(np.flatnonzero(np.abs(fall.qd[:, validation.ANKLE]) > cut)[0])
    assert crossed < fell // 2
    late = Objective(walk_strides=6, first=3, last=4, speed_cutoff=cut)
    assert score(weak, base, late) == 1e6 * (2.0 - crossed / ticks) > 1e6 * (2.0 - fell / ticks)
    # the header names a cutoff; a search without one writes the header it always wrote
    res = CmaResult(np.zeros(Layout().size), 1.0, 1, [1.0])
    named = provenance(base, res, Search(), Layout(), below)
    assert named["speed_cutoff"].startswith(f"{peak - 0.01!r} rad/s")
    assert "speed_cutoff" not in provenance(base, res, Search(), Layout(), short)
    assert "walk_strides=6" in named["objective"]
    with pytest.raises(BodyParameterError, match=r"speed_cutoff: 9\.0 rad/s is not in"):
        Objective(speed_cutoff=9.0)
    with pytest.raises(BodyParameterError, match="objective strides"):
        Objective(walk_strides=7, last=7)


def test_a_gait_retimed_to_a_stride_time_keeps_its_paths(base: reference.ReferenceGait) -> None:
    # the 1.3 m/s search's start: the 1.1 gait retimed to the speed model's 1.057 s stride
    g = reference.time_scaled(base, 1.3, 1.057)
    assert g.n == 1057 and g.speed == 1.3
    ratio = g.n / base.n
    assert g.q[:, 1].max() == pytest.approx(base.q[:, 1].max(), abs=1e-3)  # same knee path
    assert g.qd[:, 1].max() == pytest.approx(base.qd[:, 1].max() / ratio, rel=0.01)
    assert g.start is not None and base.start is not None
    assert np.allclose(g.start[8:], base.start[8:] / ratio)
    assert "retimed to 1057 ticks" in g.provenance["time_scaled"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--optimise", "--generations", "-1"], "--generations -1: must be >= 0"),
        (["--optimise", "--workers", "0"], "--workers 0: must be >= 1"),
        (["--optimise", "--popsize", "2"], "--popsize 2: must be >= 4"),
        (["--base-speed", "1.1"], "--base-speed: only with --optimise"),
        (["--foot-case", "rigid_plate"], "--foot-case rigid_plate: only with --optimise"),
        (["--start-from", "g0.csv"], "--start-from: only with --optimise"),
        (["--walk-strides", "21"], "--walk-strides: only with --optimise"),
        (["--speed-cutoff", "6"], "--speed-cutoff: only with --optimise"),
        (["--optimise", "--speed-cutoff", "8.5"], "speed_cutoff: 8.5 rad/s is not in (0, 8]"),
        (["--optimise", "--walk-strides", "7"], "objective strides: need 1 <= first (4)"),
        (["--optimise", "--start-from", "/nonexistent/g.csv"], "--start-from /nonexistent"),
        (["--sigma0", "0.2"], "--sigma0: only with --optimise"),
        (["--optimise", "--sigma0", "0"], "--sigma0 0.0: must be in (0, 10]"),
    ],
)
def test_find_gait_refuses_bad_optimise_options_before_searching(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from exo_pantoe_sim.body.cli import main

    out = tmp_path / "g.csv"
    assert main(["find-gait", "--out", str(out), "--strides", "0", *argv]) == 2
    assert message in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize(
    ("argv", "retimed"),
    [
        (["--set", "strength=0.25"], "reference_gait_1p1mps_s0p25.csv"),
        (
            ["--set", "strength=0.25", "--foot-case", "rigid_plate"],
            "reference_gait_1p1mps_rigid_plate.csv",
        ),
        ([], "reference_gait_1p1mps.csv"),
    ],
)
def test_a_search_from_another_speed_starts_from_the_gait_that_foot_and_strength_walk_there(
    argv: list[str], retimed: str, tmp_path: Path
) -> None:
    # `--base-speed 1.1`: the 1.1 m/s gait this body's foot and strength walk, retimed to
    # the new speed's stride (zero generations: the start itself is written)
    from exo_pantoe_sim.body.cli import main

    out = tmp_path / "g.csv"
    args = ["find-gait", "--optimise", "--base-speed", "1.1", "--speed", "1.3"]
    args += ["--stride-time", "1.057", "--generations", "0", "--walk-strides", "8"]
    assert main([*args, "--out", str(out), *argv]) == 0
    gait = reference.ReferenceGait.from_csv(out.read_text())
    assert gait.n == 1057
    assert gait.provenance["base_time_scaled"].startswith(
        f"from the 1.1 m/s gait ({retimed}) retimed to 1057 ticks"
    )
    # the retimed gait's own search (its decision vector) is what the new search's base was
    from importlib import resources

    data = resources.files("exo_pantoe_sim.body").joinpath("data")
    named = reference.ReferenceGait.from_csv(data.joinpath(retimed).read_text())
    assert gait.provenance["base_decision_vector"] == named.provenance["decision_vector"]
