"""Energy books of the MuJoCo body (issue 14): every term's work closes on the energy change."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import numpy.typing as npt
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body import reference
from exo_pantoe_sim.body.energy import EnergyBook
from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import FOOT_CASES
from exo_pantoe_sim.body.sim import BodySim, walk

mujoco = pytest.importorskip("mujoco")
P = body_params.load()
GAIT = reference.load(1.1)
STRIDES = 3
Array = npt.NDArray[np.float64]


def _device(t: float) -> Array:
    """A device torque that works both ways: ankle 15 N m at the stride's period, toe 1.5 N m
    at 2 Hz (exo ankle plantarflexion +, toe dorsiflexion +)."""
    return np.array([15.0 * math.sin(2 * math.pi * t / 1.149), 1.5 * math.sin(4 * math.pi * t)])


@dataclass
class Books:
    names: tuple[str, ...]
    residual: Array  # per tick boundary: E - E0 - sum(work), the spec's energy [J]
    shadow: Array  # the same on E - h/2 dPE/dt [J]
    positive: Array  # positive work of all terms, running [J]
    work: Array  # (ticks, terms) running [J]


@functools.cache
def _walk(case: str, device: bool, booking: str = "mid", split: bool = True) -> Books:
    # the guide check off: the rigid plate's walk on this gait passes it (test_body_foot_cases)
    sim = BodySim(P, GAIT, foot_case=case, guide_limit=False)
    book = EnergyBook(sim, booking, contact_split=split)
    sim.energy_book = book
    n = STRIDES * GAIT.n + 2  # the books settle one substep behind: one tick more
    res, sh, pos = np.zeros(n), np.zeros(n), np.zeros(n)
    work = np.zeros((n, len(book.names)))

    def after(i: int) -> None:
        if device:
            sim.device_torque[:] = _device(sim.tick_count * P["tick"])
        res[i], sh[i] = book.residual(), book.shadow_residual()
        pos[i] = book.settled_positive.sum()
        work[i] = book.settled_work

    tr = walk(sim, n, after_tick=after)
    assert len(tr.t) == n
    # tick i's books are complete at i + 1 (first entry: no step settled yet)
    return Books(book.names, res[1:], sh[1:], pos[1:], work[1:])


def _per_stride(b: Books, x: Array) -> Array:
    edges = np.arange(STRIDES + 1) * GAIT.n
    return np.diff(x[edges], axis=0)


def _per_tick_over_flow(b: Books, x: Array) -> Array:
    """|residual change| per tick / the tick's work flow (sum over terms of |work|)."""
    flow = np.abs(np.diff(b.work, axis=0)).sum(axis=1)
    return np.abs(np.diff(x)) / flow


@pytest.mark.parametrize("device", [False, True], ids=["no_device", "device"])
@pytest.mark.parametrize("case", FOOT_CASES)
def test_the_books_close_per_stride_and_per_tick(case: str, device: bool) -> None:
    b = _walk(case, device)
    names = dict(zip(b.names, range(len(b.names)), strict=True))
    total = _per_stride(b, b.work)
    positive = _per_stride(b, b.positive)
    # per stride: |change of E - sum of works| <= 1 % of the positive work of all terms, on the
    # spec's energy (kinetic + gravitational + MuJoCo springs); measured <= 0.07 %
    closure = np.abs(_per_stride(b, b.residual)) / positive
    assert np.all(closure <= 0.01), closure
    # per tick: <= 5 % of the tick's work flow, on the integrator's shadow energy (docs/wearer.md:
    # against the tick's positive work alone, quiet ticks read up to 88 %); measured <= 0.9 %
    assert np.max(_per_tick_over_flow(b, b.shadow)) <= 0.05
    # the books are not trivially small: the wearer works, the contact dissipates
    assert np.all(positive > 150.0)
    contact = total[:, names["contact_normal"]] + total[:, names["contact_friction"]]
    assert np.all(contact < -10.0)
    dev = total[:, names["device_ankle"]]
    if device:
        # the sine works both ways: its net work per stride can cancel (0.23 J in one
        # rigid-plate stride of the optimised gait), its swing within each stride does not
        # (measured 6.9-9.8 J)
        edges = np.arange(STRIDES + 1) * GAIT.n
        swing = [np.ptp(b.work[a : c + 1, names["device_ankle"]]) for a, c in pairwise(edges)]
        assert np.all(np.asarray(swing) > 1.0) and np.any(np.abs(dev) > 1.0)
        if case != "rigid_plate":
            assert np.any(total[:, names["device_toe"]] != 0.0)
    else:
        assert np.all(dev == 0.0)
    if case == "rigid_plate":  # no toe DOF: neither the device nor the wearer works on it
        assert "wearer_toe_r" not in names and np.all(total[:, names["device_toe"]] == 0.0)


def test_dropping_the_contact_or_booking_with_start_velocity_breaks_the_closure() -> None:
    for case in ("active_toe", "rigid_plate"):
        b = _walk(case, True)
        i = list(b.names).index
        contact = b.work[:, i("contact_normal")] + b.work[:, i("contact_friction")]
        without = _per_stride(b, b.residual + contact) / _per_stride(b, b.positive)
        assert np.all(np.abs(without) > 0.05)  # the contact's dissipation is then unexplained
        # start-of-step velocity: a first-order error h F . dv / 2 per step, worse in every case
        # (measured on the optimised gait per tick 2.3 % vs 0.61 % active, 4.2 % vs 0.60 % rigid;
        # per stride 0.74-0.79 % vs 0.056 % active, 0.72-1.01 % vs 0.049 % rigid; on the learning
        # search's gait, whose rigid-plate toe contact slid and dissipated up to 1.3 J in a tick,
        # 4.6 % vs 0.8 % active, 108 % vs 0.7 % rigid per tick, beyond the test's limits there)
        start = _walk(case, True, "start")
        mid_tick = np.max(_per_tick_over_flow(b, b.shadow))
        start_tick = np.max(_per_tick_over_flow(start, start.shadow))
        assert start_tick > 3.0 * mid_tick
        mid_stride = np.max(np.abs(_per_stride(b, b.residual)) / _per_stride(b, b.positive))
        start_stride = np.abs(_per_stride(start, start.residual)) / _per_stride(
            start, start.positive
        )
        assert np.all(start_stride > 5.0 * mid_stride)


def test_device_work_is_the_applied_torque_times_the_joint_motion() -> None:
    # independent of the book's arrays: the exo ankle's torque x its own velocities and angles
    sim = BodySim(P, GAIT, guide_limit=False)
    book = EnergyBook(sim)
    sim.energy_book = book
    ankle, h = sim.device_dofs()[0], P["tick"]
    mid = by_angle = flow = 0.0
    for _ in range(600):
        tau = _device(sim.tick_count * P["tick"])
        sim.device_torque[:] = tau
        q0, v0 = float(sim.data.qpos[sim.qadr[2]]), float(sim.data.qvel[ankle])
        sim.tick()
        assert sim.data.qfrc_applied[ankle] == tau[0]
        mid += tau[0] * h * 0.5 * (v0 + float(sim.data.qvel[ankle]))
        step = tau[0] * (float(sim.data.qpos[sim.qadr[2]]) - q0)
        by_angle += step
        flow += abs(step)
    assert book.work[0] == pytest.approx(mid, rel=1e-9)
    # the angle moved with the end velocity (q1 = q0 + h v1): the two differ by h tau dv / 2 per
    # step, a small share of the work that flowed
    assert abs(book.work[0] - by_angle) < 0.05 * flow
    assert flow > 0.5


@pytest.mark.parametrize("case", ["active_toe", "rigid_plate"])
def test_the_unsplit_contact_term_is_the_sum_of_normal_and_friction(case: str) -> None:
    split, one = _walk(case, True), _walk(case, True, split=False)
    assert one.names[:-1] == split.names[:-2] and one.names[-1] == "contact"
    assert np.allclose(one.work[:, :-1], split.work[:, :-2], rtol=1e-9, atol=1e-9)
    assert np.allclose(one.work[:, -1], split.work[:, -2:].sum(axis=1), rtol=1e-9, atol=1e-9)
    assert np.all(np.isfinite(one.residual))
    assert np.max(np.abs(_per_stride(one, one.residual)) / _per_stride(one, one.positive)) < 0.01


def test_a_bad_booking_is_refused() -> None:
    with pytest.raises(BodyError, match="booking: 'end' is not one of mid, start"):
        EnergyBook(BodySim(P, GAIT), "end")


def test_joint_damping_is_booked_as_passive_dissipation() -> None:
    # the body file has no joint damping; give the knees some (MuJoCo integrates it implicitly,
    # with the actuators' damping, in qDeriv) and the books must still close
    sim = BodySim(P, GAIT, guide_limit=False)
    knees = [sim.dadr[sim.joints.index(j)] for j in ("knee_r", "knee_l")]
    sim.model.dof_damping[knees] = 2.0
    book = EnergyBook(sim)
    sim.energy_book = book
    walk(sim, GAIT.n + 1)
    damping = book.by_name()["damping"]
    assert damping < -1.0  # dissipative, and not small
    closure = abs(book.residual()) / float(book.settled_positive.sum())
    assert closure < 0.01
    # the same walk booked without the damping term would not close
    assert abs(book.residual() + damping) / float(book.settled_positive.sum()) > 0.05
