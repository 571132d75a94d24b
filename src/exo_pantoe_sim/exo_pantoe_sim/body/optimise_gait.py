"""A reference gait by trajectory optimisation: a shooting tracking simulation (issue 13).

Decision vector `x` (unit-scaled; `Layout`): a low-dimensional periodic correction of a base
gait (the output of find_gait's learning): per wearer joint kind a few Fourier coefficients in
the leg's own cycle added to the reference angle (the velocity gets the derivative) and to the
feedforward, shared by both legs half a stride apart; a term of its own on the exo ankle's
feedforward (the device's masses are on that leg); and a time warp of every joint reference,
phi -> phi + shift + a cos(2 pi phi) + b sin(2 pi phi) in the leg's cycle. The guide targets
and the base's start state are kept.

Objective (`objective`): walk the corrected gait fresh from its start state (`BodySim` on the
objective's foot case, default active_toe, with the validation's run checks, guide-force limit
on) for `walk_strides` strides and compute the validation rows (`validation.evaluate`) on exo
strides `first`..`last` of that walk: the same
normative data (S1) and the same measurement as the check, on the first strides of the very
walk the check makes (docs/wearer.md says so). Each row is scaled to 0 at its band's centre
(or at 0 for a row bounded by 0) and 1 at its edge and counted squared, plus a steep hinge
beyond 0.9 of the band; hip and knee add their tracking error against S1's mean in S1's SD
and a hinge on the row's excess; the exo ankle's angle and speed add a hinge at the device's
range and velocity limit; a walk that ends early costs FAIL x (2 - the fraction it walked),
more than any walk that finishes. The validation check itself stays a separate 21-stride
walk (`exo-pantoe-sim validate`).

Optimiser: CMA-ES (`cma_es`, Hansen's (mu/mu_w, lambda) with rank-one and rank-mu updates),
seeded, evaluations in a process pool (each one an independent walk), so a search is
deterministic for a given seed and worker count alike.
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body import validation
from exo_pantoe_sim.body.errors import BodyParameterError
from exo_pantoe_sim.body.mjcf import DEFAULT_FOOT_CASE, FOOT_CASES, LEGS, WEARER_JOINTS
from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.body.reference import ReferenceGait
from exo_pantoe_sim.body.sim import BodySim, walk

Array = npt.NDArray[np.float64]
FAIL = 1.0e6  # an ended walk's cost scale: above any walk that finishes
HINGE = 50.0  # weight of a row's excess beyond HINGE_AT of its band
HINGE_AT = 0.9
ANGLE_EXCESS_SCALE = 2.0  # [deg] a hip/knee excess of this counts 1 (squared, x HINGE)
ANGLE_EXCESS_MARGIN = 0.5  # [deg] hinge starts this far inside S1's mean +- 2 SD
EXO_ANKLE_MARGIN_DEG = 1.0  # inside Table I's range (the device's safety layer trips at it)
EXO_ANKLE_SPEED_LIMIT = 7.5  # [rad/s] below the device's 8 rad/s velocity limit


@dataclass(frozen=True)
class Layout:
    """What the decision vector corrects, and the physical size of one unit of it."""

    angle_joints: tuple[str, ...] = ("hip", "knee", "ankle")
    ff_joints: tuple[str, ...] = ("hip", "knee", "ankle")
    exo_ankle_ff: bool = True
    harmonics: int = 2  # constant + cos/sin of 1..harmonics per corrected channel
    warp: bool = True  # shift, cos, sin of the references' time warp
    angle_unit_deg: float = 2.0
    ff_unit: float = 5.0  # [N m]
    warp_unit: float = 0.01  # [fraction of the cycle]

    @property
    def per_channel(self) -> int:
        return 1 + 2 * self.harmonics

    @property
    def size(self) -> int:
        channels = len(self.angle_joints) + len(self.ff_joints) + int(self.exo_ankle_ff)
        return channels * self.per_channel + (3 if self.warp else 0)


def _basis(phi: Array, harmonics: int) -> tuple[Array, Array]:
    """Fourier basis in a cycle fraction and its derivative per cycle fraction."""
    cols, dcols = [np.ones_like(phi)], [np.zeros_like(phi)]
    for k in range(1, harmonics + 1):
        w = 2.0 * math.pi * k
        cols += [np.cos(w * phi), np.sin(w * phi)]
        dcols += [-w * np.sin(w * phi), w * np.cos(w * phi)]
    return np.stack(cols, 1), np.stack(dcols, 1)


def _periodic_at(a: Array, u: Array) -> Array:
    """Columns of a periodic (n, c) table read at cycle fractions u (linear interpolation)."""
    n = a.shape[0]
    pos = np.mod(u, 1.0) * n
    i0 = np.floor(pos).astype(np.int64) % n
    f = (pos - np.floor(pos))[:, None]
    return (1.0 - f) * a[i0] + f * a[(i0 + 1) % n]


def apply(base: ReferenceGait, x: Array, layout: Layout = Layout()) -> ReferenceGait:
    """The base gait corrected by decision vector x (module docstring); guide and start kept."""
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (layout.size,) or not np.all(np.isfinite(x)):
        raise BodyParameterError(
            f"decision vector: expected {layout.size} finite values, got shape {x.shape}"
        )
    n, period = base.n, base.stride_time
    grid = np.arange(n) / n
    q, qd, ff = base.q.copy(), base.qd.copy(), base.ff.copy()
    m = layout.per_channel
    warp = x[-3:] * layout.warp_unit if layout.warp else np.zeros(3)
    for li, leg in enumerate(LEGS):
        phi = (grid + 0.5 * li) % 1.0  # the leg's own cycle
        cols = [WEARER_JOINTS.index(f"{j}_{leg}") for j in ("hip", "knee", "ankle", "toe")]
        if layout.warp:
            s, a, b = warp
            u = phi + s + a * np.cos(2 * math.pi * phi) + b * np.sin(2 * math.pi * phi)
            rate = 1.0 - 2 * math.pi * a * np.sin(2 * math.pi * phi)
            rate += 2 * math.pi * b * np.cos(2 * math.pi * phi)
            if np.any(rate <= 0.1):
                raise BodyParameterError("decision vector: the time warp folds the cycle")
            src = u - 0.5 * li  # back to the stride's phase, where the base is tabled
            q[:, cols] = _periodic_at(base.q[:, cols], src)
            qd[:, cols] = _periodic_at(base.qd[:, cols], src) * rate[:, None]
            ff[:, cols] = _periodic_at(base.ff[:, cols], src)
        basis, dbasis = _basis(phi, layout.harmonics)
        k = 0
        for joint in layout.angle_joints:
            c = x[k : k + m] * math.radians(layout.angle_unit_deg)
            col = WEARER_JOINTS.index(f"{joint}_{leg}")
            q[:, col] += basis @ c
            qd[:, col] += dbasis @ c / period
            k += m
        for joint in layout.ff_joints:
            ff[:, WEARER_JOINTS.index(f"{joint}_{leg}")] += basis @ x[k : k + m] * layout.ff_unit
            k += m
        if layout.exo_ankle_ff:
            if leg == "r":
                ff[:, WEARER_JOINTS.index("ankle_r")] += basis @ x[k : k + m] * layout.ff_unit
            k += m
    prov = {"source": "optimise_gait: shooting trajectory optimisation of a base gait"}
    g = ReferenceGait(base.speed, base.tick, q, qd, ff, base.guide.copy(), prov, base.start)
    g.check()
    return g


@dataclass(frozen=True)
class Objective:
    """The tracking simulation's walk and the strides it is measured on."""

    walk_strides: int = 9
    first: int = validation.FIRST_STRIDE  # exo strides first..last of that walk
    last: int = 7
    # the exo foot the body walks on (mjcf.FOOT_CASES); out of the repr so that a search on the
    # default foot writes the header it always wrote (`provenance` names any other foot case)
    foot_case: str = field(default=DEFAULT_FOOT_CASE, repr=False)
    # [rad/s] the device's safety layer ends the whole stack's walk at its velocity limit: with
    # a cutoff, a bare walk whose exo ankle passes it counts as ended at that tick (FAIL x (2 -
    # the fraction walked to it)), whichever stride it is in. The bare body does not carry the
    # device's torque, so the cutoff sits below the limit by the measured bare-vs-stack gap
    # (docs/wearer.md). None: no cutoff (every shipped gait's objective; out of the repr, as
    # foot_case, so their headers are unchanged; `provenance` names a cutoff)
    speed_cutoff: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.foot_case not in FOOT_CASES:
            raise BodyParameterError(
                f"objective foot_case: {self.foot_case!r} is not one of {', '.join(FOOT_CASES)}"
            )
        if not 1 <= self.first <= self.last < self.walk_strides:
            raise BodyParameterError(
                f"objective strides: need 1 <= first ({self.first}) <= last ({self.last}) < "
                f"walk_strides ({self.walk_strides})"
            )
        if self.speed_cutoff is not None and not 0.0 < self.speed_cutoff <= 8.0:
            raise BodyParameterError(
                f"objective speed_cutoff: {self.speed_cutoff} rad/s is not in (0, 8] (the "
                "device's velocity limit)"
            )


def _row_cost(row: validation.Row) -> float:
    if math.isinf(row.low):  # hip / knee excess over S1's band [deg]
        d = max(0.0, row.value + ANGLE_EXCESS_MARGIN) / ANGLE_EXCESS_SCALE
        return HINGE * d * d
    if row.low == 0.0:
        d = row.value / row.high
    else:
        d = (row.value - 0.5 * (row.low + row.high)) / (0.5 * (row.high - row.low))
    return d * d + HINGE * max(0.0, abs(d) - HINGE_AT) ** 2


def score(p: BodyParams, gait: ReferenceGait, obj: Objective = Objective()) -> float:
    """The objective of one corrected gait (module docstring); lower is better."""
    ticks = obj.walk_strides * gait.n
    trace = walk(BodySim(p, gait, foot_case=obj.foot_case), ticks, raise_on_end=False)
    walked = trace.t.shape[0] / ticks
    if obj.speed_cutoff is not None:
        over = np.flatnonzero(np.abs(trace.qd[:, validation.ANKLE]) > obj.speed_cutoff)
        if over.size:  # the device would have latched its fault here, before any later fall
            return FAIL * (2.0 - over[0] / ticks)
    if trace.ended is not None:
        return FAIL * (2.0 - walked)
    try:
        result = validation.evaluate(trace, p, p["tick"], first=obj.first, last=obj.last)
    except ValueError:  # too few heel strikes: the foot does not step like a gait
        return FAIL * 1.0
    cost = sum(_row_cost(r) for r in result.rows)
    nrm = validation.normative()
    for key, mean, sd in (("hip", nrm.hip_mean, nrm.hip_sd), ("knee", nrm.knee_mean, nrm.knee_sd)):
        cost += float(np.mean(((result.curves[key] - mean) / sd) ** 2)) / 4.0
    ankle = validation.ANKLE
    lo = math.radians(p["exo_ankle_min_deg"] + EXO_ANKLE_MARGIN_DEG)
    hi = math.radians(p["exo_ankle_max_deg"] - EXO_ANKLE_MARGIN_DEG)
    out = max(0.0, lo - float(trace.q[:, ankle].min()), float(trace.q[:, ankle].max()) - hi)
    fast = max(0.0, float(np.abs(trace.qd[:, ankle]).max()) - EXO_ANKLE_SPEED_LIMIT)
    cost += HINGE * (math.degrees(out) ** 2 + fast**2)
    return float(cost)


# ---- the search -------------------------------------------------------------------------
_WORK: tuple[BodyParams, ReferenceGait, Layout, Objective] | None = None


def _init_worker(work: tuple[BodyParams, ReferenceGait, Layout, Objective]) -> None:
    global _WORK
    _WORK = work


def _evaluate(x: Array) -> float:
    if _WORK is None:
        raise RuntimeError("optimise_gait worker not initialised")
    p, base, layout, obj = _WORK
    try:
        gait = apply(base, x, layout)
    except BodyParameterError:  # a folding warp: not a gait
        return FAIL * 2.0
    return score(p, gait, obj)


@dataclass(frozen=True)
class CmaResult:
    x: Array  # the best point evaluated
    value: float
    evaluations: int
    history: list[float]  # best value after each generation (generation 0: x0 alone)


def cma_es(
    f_batch: Callable[[Array], Array],
    x0: Array,
    sigma0: float,
    *,
    generations: int,
    seed: int,
    popsize: int | None = None,
    log: Callable[[str], None] = print,
) -> CmaResult:
    """Minimise f by CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016, with its
    default parameters); f_batch maps a (lambda, n) array to lambda values. x0 is evaluated
    first; the best point ever evaluated is returned."""
    n = x0.shape[0]
    lam = popsize if popsize is not None else 4 + int(3 * math.log(n))
    mu = lam // 2
    w = math.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mueff = 1.0 / float(np.sum(w**2))
    cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
    cs = (mueff + 2) / (n + mueff + 5)
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    damps = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    chi_n = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    rng = np.random.default_rng(seed)
    mean, sigma = x0.astype(np.float64).copy(), float(sigma0)
    cov, pc, ps = np.eye(n), np.zeros(n), np.zeros(n)
    basis, diag = np.eye(n), np.ones(n)
    best_x, best = mean.copy(), float(f_batch(mean[None, :])[0])
    evaluations, history = 1, [best]
    log(f"generation 0: f(x0) = {best:.4g}")
    for gen in range(1, generations + 1):
        y = rng.standard_normal((lam, n)) @ (basis * diag).T
        xs = mean + sigma * y
        f = np.asarray(f_batch(xs), dtype=np.float64)
        evaluations += lam
        order = np.argsort(f, kind="stable")
        if f[order[0]] < best:
            best, best_x = float(f[order[0]]), xs[order[0]].copy()
        history.append(best)
        ysel = y[order[:mu]]
        yw = w @ ysel
        mean = mean + sigma * yw
        inv_sqrt = basis @ np.diag(1.0 / diag) @ basis.T
        ps = (1 - cs) * ps + math.sqrt(cs * (2 - cs) * mueff) * (inv_sqrt @ yw)
        norm_ps = float(np.linalg.norm(ps))
        hsig = norm_ps / math.sqrt(1 - (1 - cs) ** (2 * gen)) / chi_n < 1.4 + 2 / (n + 1)
        pc = (1 - cc) * pc + float(hsig) * math.sqrt(cc * (2 - cc) * mueff) * yw
        cov = (
            (1 - c1 - cmu) * cov
            + c1 * (np.outer(pc, pc) + (1 - float(hsig)) * cc * (2 - cc) * cov)
            + cmu * (ysel.T * w) @ ysel
        )
        sigma *= math.exp((cs / damps) * (norm_ps / chi_n - 1))
        cov = np.triu(cov) + np.triu(cov, 1).T
        d2, basis = np.linalg.eigh(cov)
        diag = np.sqrt(np.maximum(d2, 1e-20))
        log(
            f"generation {gen}: best {best:.4g}, this generation {f[order[0]]:.4g} .. "
            f"median {float(np.median(f)):.4g}, sigma {sigma:.3g}"
        )
    return CmaResult(best_x, best, evaluations, history)


@dataclass(frozen=True)
class Search:
    generations: int = 60
    seed: int = 1
    sigma0: float = 0.5  # in decision units
    popsize: int | None = None  # None: CMA-ES's default 4 + 3 ln(n)
    workers: int = 2


def optimise(
    p: BodyParams,
    base: ReferenceGait,
    *,
    search: Search = Search(),
    layout: Layout = Layout(),
    objective: Objective = Objective(),
    start: ReferenceGait | None = None,
    log: Callable[[str], None] = print,
) -> tuple[ReferenceGait, CmaResult]:
    """Search the decision vector from 0 (the base itself), or from the decision vector of
    `start`, an earlier search's gait file on the same base and layout (a warm start: its
    generations are not lost); returns the corrected gait with its provenance (base,
    objective, start, decision vector, optimiser, seed, evaluations, best).
    The base is taken in its file form (9 digits), so a base read from a gait file and the
    same gait straight from a search give the same search, and `rebuild` the same file."""
    base = canonical(base)
    work = (p, base, layout, objective)
    x0 = np.zeros(layout.size) if start is None else start_point(base, start, layout)
    with _evaluator(search.workers, work) as evaluate_all:
        res = cma_es(
            evaluate_all,
            x0,
            search.sigma0,
            generations=search.generations,
            seed=search.seed,
            popsize=search.popsize,
            log=log,
        )
    gait = apply(base, res.x, layout)
    gait.provenance = provenance(base, res, search, layout, objective, p=p, start=start)
    return gait, res


def start_point(base: ReferenceGait, start: ReferenceGait, layout: Layout) -> Array:
    """The decision vector of an earlier search's gait, refused unless that search corrected
    this very base (its `base_decision_vector`, or none for a base that is no search's) with
    this layout: the same vector on another base is another gait."""
    prov = start.provenance
    if prov.get("decision") != repr(layout):
        raise BodyParameterError(
            f"start gait: decision layout {prov.get('decision')!r} != {layout!r}"
        )
    if prov.get("base_decision_vector") != base.provenance.get("decision_vector"):
        raise BodyParameterError(
            "start gait: its base (base_decision_vector in its header) is not this search's base"
        )
    x0 = decision_vector(start)
    if x0.shape != (layout.size,):
        raise BodyParameterError(
            f"start gait: decision_vector has {x0.shape[0]} values, the layout {layout.size}"
        )
    return x0


@contextmanager
def _evaluator(
    workers: int, work: tuple[BodyParams, ReferenceGait, Layout, Objective]
) -> Iterator[Callable[[Array], Array]]:
    """Objective values of a generation's candidates, in `workers` forked processes (each an
    independent walk) or in this one."""
    if workers > 1:
        ctx = multiprocessing.get_context("fork")
        with ctx.Pool(workers, initializer=_init_worker, initargs=(work,)) as pool:
            yield lambda xs: np.array(pool.map(_evaluate, list(xs)))
    else:
        _init_worker(work)
        yield lambda xs: np.array([_evaluate(x) for x in xs])


def canonical(gait: ReferenceGait) -> ReferenceGait:
    """The gait as its file holds it (to_csv's 9 significant digits)."""
    return ReferenceGait.from_csv(gait.to_csv())


def provenance(
    base: ReferenceGait,
    res: CmaResult,
    search: Search,
    layout: Layout,
    objective: Objective,
    *,
    p: BodyParams | None = None,
    start: ReferenceGait | None = None,
) -> dict[str, str]:
    # the body's overridden values (`--set`, with_values) are part of what the gait was
    # trained on: a weak ankle's gait records its strength
    overrides = {} if p is None else {k: p[k] for k in p if p.entry(k).source == "override"}
    body = "the packaged body.yaml of this commit unless overridden"
    if overrides:
        body = "the packaged body.yaml of this commit with overrides: " + " ".join(
            f"{k}={v!r}" for k, v in overrides.items()
        )
    return {
        "source": "optimise_gait: shooting trajectory optimisation (tracking simulation) of "
        "the base gait below; guide targets and start state are the base's",
        **{
            f"base_{k}": base.provenance[k]
            for k in ("source", "settings", "steps", "time_scaled", "decision_vector")
            if k in base.provenance
        },
        "stride_time_s": f"{base.stride_time:.4f}",
        "body": body,
        "objective": f"{objective!r}: validation rows of exo strides {objective.first}.."
        f"{objective.last} of a fresh walk (S1, the check's own data), each scaled to its band, "
        "squared, hinge x50 beyond 0.9 of it; hip/knee tracking in S1's SD; exo ankle range "
        "and speed hinges; ended walk 1e6 x (2 - fraction walked)",
        **(
            {"foot_case": f"{objective.foot_case}: the body walks this exo foot (mjcf.py)"}
            if objective.foot_case != DEFAULT_FOOT_CASE
            else {}
        ),
        **(
            {
                "speed_cutoff": f"{objective.speed_cutoff!r} rad/s: a walk whose exo ankle "
                "passes it ends there (the device's velocity limit less the bare-vs-stack gap)"
            }
            if objective.speed_cutoff is not None
            else {}
        ),
        **(
            {
                "start": "warm start from the decision vector of an earlier search on this base "
                f"(its best_objective {start.provenance.get('best_objective')}, "
                f"{start.provenance.get('objective', '?').split(':')[0]}, "
                f"{start.provenance.get('optimiser', '?')})"
            }
            if start is not None
            else {}
        ),
        "decision": repr(layout),
        "optimiser": f"CMA-ES (optimise_gait.cma_es), {search!r}",
        "evaluations": str(res.evaluations),
        "best_objective": repr(res.value),
        "decision_vector": " ".join(repr(float(v)) for v in res.x),
    }


def decision_vector(gait: ReferenceGait) -> Array:
    """The decision vector a gait file stores (its provenance header)."""
    text = gait.provenance.get("decision_vector")
    if text is None:
        raise BodyParameterError("gait file has no decision_vector: not from optimise_gait")
    return np.array([float(v) for v in text.split()], dtype=np.float64)


def rebuild(base: ReferenceGait, shipped: ReferenceGait, layout: Layout = Layout()) -> str:
    """The gait file optimise() wrote, from its base and the decision vector in its header,
    without rerunning the search (its provenance carried over as written)."""
    if shipped.provenance.get("decision") != repr(layout):
        raise BodyParameterError(
            f"gait file decision layout {shipped.provenance.get('decision')!r} != {layout!r}"
        )
    gait = apply(canonical(base), decision_vector(shipped), layout)
    gait.provenance = dict(shipped.provenance)
    return gait.to_csv()
