"""The simulated wearer: intended ankle/toe motion, moment demand, contact loads, true events.

Pure (no rclpy, no clock): `Wearer.state(t)` is a deterministic function of (params, seed) and
the time t passed in. docs/wearer.md describes the model; the numbers below say where each
choice comes from.

Time base. Stride k starts with its heel strike at t0_k and lasts T_k = T_nom(v_k) (1 + cv z_k),
v_k the scheduled speed at t0_k, z_k ~ N(0, 1) clipped to +-3 (seeded). Within a stride the
stride phase u runs 0 -> 1 along a cubic Hermite in time whose end rates are 2 / (T_{k-1} + T_k)
and 2 / (T_k + T_{k+1}), so the phase rate (hence joint velocity) is continuous across heel
strikes even when the stride time changes. A smooth warp p = u + c_k g(u), with g(0) = g(1) = 0
and g'(0) = g'(1) = 0, moves the template's toe-off (63.2 %) to the stance fraction of v_k
(exactly, in stride time); the template phase p indexes the tables of gait_data.GaitTemplate.
Stride-to-stride amplitude variability: the stride's moment demand and its GRF gain sigma are
scaled by (1 + amplitude_cv z'_k), z'_k from a second seeded stream (it leaves the timing alone).

Joint coupling (DESIGN.md): the wearer is an impedance around the intended trajectory plus the
limb's inertia, tau_wearer = I acc_int + K (theta_int - theta) + B (omega_int - omega). A plant
integrating I theta_dd = tau_wearer + tau_device with tau_device = 0, started on the intended
trajectory, follows it exactly; device torque moves the joint against K and B.
"""

from __future__ import annotations

import bisect
import math
import random
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from exo_pantoe_control.gait_phase.events import PHASE_AFTER, Event, Phase
from exo_pantoe_sim.foot import (
    ANKLE_FROM_HEEL,
    ANKLE_HEIGHT,
    TOE_JOINT_FROM_HEEL,
    TOE_SEGMENT_LENGTH,
    contact_split,
)
from exo_pantoe_sim.gait_data import (
    REFERENCE_SPEED,
    REFERENCE_STRIDE_TIME,
    TOE_OFF,
    GaitTemplate,
    load_template,
)
from exo_pantoe_sim.wearer_errors import TimeWentBackwardsError, WearerParameterError

GRAVITY = 9.80665  # m/s^2
JOINT_NAMES = ("ankle", "toe")
EVENT_ORDER = (Event.HS, Event.FF, Event.MS, Event.HO, Event.TO)

# --- Speed model (assumptions, see docs/wearer.md) --------------------------------------------
CADENCE_EXPONENT = 0.5  # stride frequency ~ speed^0.5 (stride length and cadence share the rise)
STANCE_SLOPE_PER_MPS = -0.04  # stance fraction falls 4 % of the cycle per m/s ...
STANCE_RANGE = (0.60, 0.66)  # ... clipped here (also keeps the phase warp monotonic)
GRF_DEVIATION_EXPONENT = 2.0  # GRF peaks/valley depart from 1 BW ~ speed^2 ...
# ... with the gain sigma clipped so that G0 -> G stays monotonic on 0..1.2 BW (below ~0.72 m/s
# the shape stops flattening, above ~1.68 m/s the peaks stop growing).
GRF_GAIN_RANGE = (0.35, 1.9)
IMPULSE_SAMPLES = 400  # samples per stride for the vertical-impulse normalisation
MOMENT_EXPONENT = 0.3  # ankle moment amplitude ~ speed^0.3
STRIDE_Z_CLIP = 3.0
WARP_LIMIT = 0.15  # |c| < 1 / max|g'| = 1 / (2 pi) keeps the phase warp monotonic

# --- Anthropometry (Winter, Biomechanics and Motor Control of Human Movement, Table 4.1) ------
FOOT_MASS_FRACTION = 0.0145  # foot mass / body mass
FOOT_GYRATION_PROXIMAL = 0.690  # radius of gyration about the ankle / segment length
# Winter's foot segment is lateral malleolus -> 2nd metatarsal head; from Table I:
FOOT_SEGMENT_LENGTH = math.hypot(TOE_JOINT_FROM_HEEL - ANKLE_FROM_HEEL, ANKLE_HEIGHT)  # 0.144 m
TOE_MASS_FRACTION_OF_FOOT = 0.1  # assumption: phalanges ~ 10 % of the foot mass

# Parameter ranges: (low, high) per numeric field, used by validation and in error messages.
RANGES: dict[str, tuple[float, float]] = {
    "body_mass": (30.0, 200.0),
    "speed": (0.4, 2.0),
    "stride_cv": (0.0, 0.1),
    "amplitude_cv": (0.0, 0.2),
    "ankle_stiffness": (0.0, 5000.0),
    "ankle_damping": (0.0, 100.0),
    "toe_stiffness": (0.0, 1000.0),
    "toe_damping": (0.0, 20.0),
}
CADENCE_RANGE = (60.0, 160.0)  # steps/min, or 0 = from the speed relation


def nominal_stride_time(speed: float) -> float:
    """Stride time [s] at a speed [m/s]: S1's 1.091 s at 1.22 m/s, frequency ~ speed^0.5."""
    return REFERENCE_STRIDE_TIME * (REFERENCE_SPEED / speed) ** CADENCE_EXPONENT


def stance_fraction(speed: float) -> float:
    """Stance time / stride time at a speed: S1's 0.632 at 1.22 m/s, -0.04 per m/s, clipped."""
    s = TOE_OFF + STANCE_SLOPE_PER_MPS * (speed - REFERENCE_SPEED)
    return min(max(s, STANCE_RANGE[0]), STANCE_RANGE[1])


@dataclass(frozen=True)
class WearerParams:
    """The simulated wearer. Defaults: the paper's subject walking at 1.1 m/s.

    Joint impedance defaults (assumptions, stated in docs/wearer.md): ankle K = 400 N m/rad,
    about the normative mid-stance quasi-stiffness (5.1 N m/(kg rad), impedance_references.md)
    at 75 kg and above the 170-290 N m/rad of Sup et al. 2009's stance impedances ("stiff by
    default"); B = 3 N m s/rad (damping ratio ~0.7 with the foot inertia). Toe K = 20 N m/rad,
    B = 0.1 N m s/rad: no published toe impedance exists; chosen soft, damping ratio ~0.7.
    stride_cv: coefficient of variation of the stride time; amplitude_cv: of the stride's moment
    demand and vertical-GRF gain (both seeded). speed_schedule: (time s, speed m/s) breakpoints,
    piecewise-linear, held before the first and after the last; empty = constant `speed`.
    cadence: steps/min at `speed` (0 = from the speed relation: 104.5 at 1.1 m/s); under a
    schedule the stride frequency still scales as speed^0.5 from there.
    """

    body_mass: float = 75.0
    speed: float = 1.1
    speed_schedule: tuple[tuple[float, float], ...] = ()
    cadence: float = 0.0
    stride_cv: float = 0.02
    amplitude_cv: float = 0.03
    ankle_stiffness: float = 400.0
    ankle_damping: float = 3.0
    toe_stiffness: float = 20.0
    toe_damping: float = 0.1
    free_limb: bool = False

    def __post_init__(self) -> None:
        for name, (lo, hi) in RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise WearerParameterError(
                    f"{name} must be a number in [{lo}, {hi}], got {value!r}"
                )
            if not (math.isfinite(value) and lo <= value <= hi):
                raise WearerParameterError(f"{name} must be in [{lo}, {hi}], got {value!r}")
        if not isinstance(self.free_limb, bool):
            raise WearerParameterError(f"free_limb must be a bool, got {self.free_limb!r}")
        if isinstance(self.cadence, bool) or not isinstance(self.cadence, int | float):
            raise WearerParameterError(f"cadence must be a number, got {self.cadence!r}")
        if not (self.cadence == 0.0 or CADENCE_RANGE[0] <= self.cadence <= CADENCE_RANGE[1]):
            raise WearerParameterError(
                f"cadence must be 0 (from speed) or in [{CADENCE_RANGE[0]}, {CADENCE_RANGE[1]}] "
                f"steps/min, got {self.cadence!r}"
            )
        lo, hi = RANGES["speed"]
        last_t = -math.inf
        for i, point in enumerate(self.speed_schedule):
            if len(point) != 2:
                raise WearerParameterError(
                    f"speed_schedule[{i}] must be a (time s, speed m/s) pair, got {point!r}"
                )
            t, v = point
            if not (math.isfinite(t) and t >= 0.0 and t > last_t):
                raise WearerParameterError(
                    f"speed_schedule[{i}] time must be >= 0 and increasing, got {t!r}"
                )
            if not (math.isfinite(v) and lo <= v <= hi):
                raise WearerParameterError(
                    f"speed_schedule[{i}] speed must be in [{lo}, {hi}] m/s, got {v!r}"
                )
            last_t = t

    def limb_inertia(self, joint: str) -> float:
        """Wearer segment inertia about the joint [kg m^2]; 0 in free-limb mode (no wearer).

        ankle: the foot about the ankle, Winter's foot (mass 0.0145 M, radius of gyration 0.690
        of the segment length about the proximal end) with the segment length from Table I
        (ankle to toe joint, 0.144 m): 0.0108 kg m^2 at 75 kg. toe: the phalanges about the
        toe joint as a uniform rod of Table I's 79 mm, mass 10 % of the foot (assumption):
        2.3e-4 kg m^2 at 75 kg.
        """
        _check_joint(joint)
        if self.free_limb:
            return 0.0
        foot_mass = FOOT_MASS_FRACTION * self.body_mass
        if joint == "ankle":
            return foot_mass * (FOOT_GYRATION_PROXIMAL * FOOT_SEGMENT_LENGTH) ** 2
        toe_mass = TOE_MASS_FRACTION_OF_FOOT * foot_mass
        return toe_mass * TOE_SEGMENT_LENGTH**2 / 3.0

    def nominal_stride_time(self, speed: float) -> float:
        """Stride time [s] before variability at a speed, honouring `cadence` if set."""
        if self.cadence == 0.0:
            return nominal_stride_time(speed)
        return 120.0 / self.cadence * (self.speed / speed) ** CADENCE_EXPONENT

    def speed_at(self, t: float) -> float:
        """Scheduled speed at time t: piecewise-linear, held outside the breakpoints."""
        sched = self.speed_schedule
        if not sched:
            return self.speed
        if t <= sched[0][0]:
            return sched[0][1]
        if t >= sched[-1][0]:
            return sched[-1][1]
        i = bisect.bisect_right(sched, t, key=lambda point: point[0])
        (t0, v0), (t1, v1) = sched[i - 1], sched[i]
        return v0 + (v1 - v0) * (t - t0) / (t1 - t0)

    @classmethod
    def from_mapping(cls, m: Mapping[str, Any]) -> WearerParams:
        """Build from a parameter mapping (unknown keys and bad values raise, naming the key).

        `speed_schedule` may be a sequence of pairs or a flat [t0, v0, t1, v1, ...] list (the
        form a ROS double-array parameter takes).
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(m) - known)
        if unknown:
            raise WearerParameterError(
                f"unknown wearer parameter(s) {unknown}; allowed: {sorted(known)}"
            )
        kwargs: dict[str, Any] = {}
        for key, value in m.items():
            if key == "free_limb":
                if not isinstance(value, bool):
                    raise WearerParameterError(f"free_limb must be a bool, got {value!r}")
                kwargs[key] = value
            elif key == "speed_schedule":
                kwargs[key] = _parse_schedule(value)
            else:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise WearerParameterError(f"{key} must be a number, got {value!r}")
                kwargs[key] = float(value)
        return cls(**kwargs)


def _parse_schedule(value: Any) -> tuple[tuple[float, float], ...]:
    try:
        items = list(value)
        if items and all(isinstance(x, int | float) and not isinstance(x, bool) for x in items):
            if len(items) % 2:
                raise WearerParameterError(
                    f"speed_schedule as a flat list needs an even length, got {len(items)}"
                )
            return tuple((float(items[i]), float(items[i + 1])) for i in range(0, len(items), 2))
        return tuple((float(t), float(v)) for t, v in items)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, WearerParameterError):
            raise
        raise WearerParameterError(
            f"speed_schedule must be (time s, speed m/s) pairs, got {value!r}"
        ) from exc


def _check_joint(joint: str) -> None:
    if joint not in JOINT_NAMES:
        raise WearerParameterError(f"joint must be one of {JOINT_NAMES}, got {joint!r}")


@dataclass(frozen=True, slots=True)
class WearerState:
    """The wearer at one instant. Angles in rad (ankle + = plantarflexion, toe + = toe
    dorsiflexion), moments in N m (+ plantarflexor), forces in N (+ = load)."""

    time: float
    stride: int  # index of the current stride, 0 for the first (its HS is at t = 0)
    cycle_percent: float  # 100 (t - t_HS) / stride_time
    stride_time: float  # duration of the current stride [s]
    speed: float  # scheduled speed at t [m/s]
    phase: int  # events.Phase, from the noise-free contact model
    event: int  # events.Event whose exact time lies in (t_prev, t], else Event.NONE
    ankle_angle: float  # intended [rad]
    ankle_velocity: float
    ankle_acceleration: float
    toe_angle: float
    toe_velocity: float
    toe_acceleration: float
    ankle_moment_demand: float  # biological ankle moment of normal walking now [N m]
    vertical_grf: float  # [N]
    center_of_pressure: float  # [m from the heel end]; NaN in swing
    heel_load: float  # true loads [N]
    forefoot_load: float
    toe_load: float


@dataclass(frozen=True, slots=True)
class _Stride:
    index: int
    start: float
    duration: float
    speed: float  # scheduled speed at the start (sets T, stance fraction, amplitudes)
    slope0: float  # Hermite end slopes du/ds
    slope1: float
    warp: float  # c of p = u + c g(u)
    grf_gain: float  # sigma of G = G0 (1 + (sigma - 1)(G0 - 1))
    grf_scale: float  # N per unit G: body weight x vertical-impulse normalisation
    moment_gain: float  # N m/kg -> N m, includes body mass
    events: tuple[float, ...]  # exact times of HS, FF, MS, HO, TO


_REGION_AFTER_EVENT = (0, 1, 1, 2, 3)  # index into EVENT_ORDER -> foot.contact_split region
_TWO_PI = 2.0 * math.pi
_FOUR_PI = 4.0 * math.pi


def _warp_g(u: float) -> tuple[float, float, float]:
    """g(u) = sin(2 pi u)/2 - sin(4 pi u)/4 and its derivatives: 0 and flat at u = 0 and 1."""
    s2, c2 = math.sin(_TWO_PI * u), math.cos(_TWO_PI * u)
    s4, c4 = math.sin(_FOUR_PI * u), math.cos(_FOUR_PI * u)
    return (
        0.5 * s2 - 0.25 * s4,
        math.pi * (c2 - c4),
        2.0 * math.pi**2 * (2.0 * s4 - s2),
    )


def _hermite(s: float, m0: float, m1: float) -> tuple[float, float, float]:
    """u(s), du/ds, d2u/ds2 of the cubic with u(0)=0, u(1)=1, u'(0)=m0, u'(1)=m1."""
    s2 = s * s
    u = m0 * (s2 * s - 2.0 * s2 + s) + (3.0 * s2 - 2.0 * s2 * s) + m1 * (s2 * s - s2)
    du = m0 * (3.0 * s2 - 4.0 * s + 1.0) + 6.0 * (s - s2) + m1 * (3.0 * s2 - 2.0 * s)
    ddu = m0 * (6.0 * s - 4.0) + (6.0 - 12.0 * s) + m1 * (6.0 * s - 2.0)
    return u, du, ddu


def _solve_monotone(f: Any, target: float) -> float:
    """x in [0, 1] with f(x)[0] == target, for f monotone increasing returning (value, slope)."""
    lo, hi, x = 0.0, 1.0, target
    for _ in range(60):
        value, slope = f(x)
        err = value - target
        if abs(err) < 1e-14:
            return x
        if err > 0.0:
            hi = x
        else:
            lo = x
        x_new = x - err / slope if slope > 0.0 else 0.5 * (lo + hi)
        x = x_new if lo < x_new < hi else 0.5 * (lo + hi)
    return x


class Wearer:
    """A walking wearer, deterministic for (params, seed). Call `state(t)` with t non-decreasing."""

    def __init__(self, params: WearerParams, seed: int, template: GaitTemplate | None = None):
        self.params = params
        self.seed = seed
        self.template = template if template is not None else load_template()
        self._rng = random.Random(seed)  # stride times
        # A separate stream for the amplitudes: changing amplitude_cv keeps the stride times.
        self._rng_amplitude = random.Random(f"{seed}/amplitude")
        self._weight = params.body_mass * GRAVITY
        self._starts: list[float] = [0.0]
        self._durations: list[float] = [self._draw_duration(0.0)]
        self._strides: list[_Stride] = []
        self._k = 0  # current stride index
        self._last_t = -math.inf
        self._last_state: WearerState | None = None
        tpl = self.template
        self._template_events = (0.0, tpl.foot_flat, tpl.mid_stance, tpl.heel_off, tpl.toe_off)
        self._stiffness = {"ankle": params.ankle_stiffness, "toe": params.toe_stiffness}
        self._damping = {"ankle": params.ankle_damping, "toe": params.toe_damping}
        self._inertia = {j: params.limb_inertia(j) for j in JOINT_NAMES}
        grf = self.template.vertical_grf
        self._grf_reference_mean = sum(grf[:-1]) / (len(grf) - 1)

    # --- stride schedule (generated in order, so independent of the query pattern) ----------
    def _draw_duration(self, start: float) -> float:
        z = max(-STRIDE_Z_CLIP, min(STRIDE_Z_CLIP, self._rng.gauss(0.0, 1.0)))
        nominal = self.params.nominal_stride_time(self.params.speed_at(start))
        return nominal * (1.0 + self.params.stride_cv * z)

    def _stride(self, k: int) -> _Stride:
        while len(self._strides) <= k:
            self._build_next()
        return self._strides[k]

    def _build_next(self) -> None:
        k = len(self._strides)
        start, duration = self._starts[k], self._durations[k]
        if len(self._starts) == k + 1:  # draw the following stride (needed for the end rate)
            self._starts.append(start + duration)
            self._durations.append(self._draw_duration(start + duration))
        previous = self._durations[k - 1] if k > 0 else duration
        following = self._durations[k + 1]
        slope0 = 2.0 * duration / (previous + duration)
        slope1 = 2.0 * duration / (duration + following)
        speed = self.params.speed_at(start)
        stance = stance_fraction(speed)
        # Warp so that toe-off falls at `stance` of the stride's *time* (through the Hermite).
        u_stance = _hermite(stance, slope0, slope1)[0]
        warp = (TOE_OFF - u_stance) / _warp_g(u_stance)[0]
        warp = max(-WARP_LIMIT, min(WARP_LIMIT, warp))
        ratio = speed / REFERENCE_SPEED
        z = max(-STRIDE_Z_CLIP, min(STRIDE_Z_CLIP, self._rng_amplitude.gauss(0.0, 1.0)))
        vigour = 1.0 + self.params.amplitude_cv * z
        sigma = vigour * ratio**GRF_DEVIATION_EXPONENT
        sigma = min(max(sigma, GRF_GAIN_RANGE[0]), GRF_GAIN_RANGE[1])
        impulse_mean = self._grf_time_mean(slope0, slope1, warp, sigma)
        events = []
        for p_event in self._template_events:
            u_event = _solve_monotone(
                lambda u: (u + warp * _warp_g(u)[0], 1.0 + warp * _warp_g(u)[1]), p_event
            )
            s_event = _solve_monotone(lambda s: _hermite(s, slope0, slope1)[:2], u_event)
            events.append(start + s_event * duration)
        events[0] = start
        self._strides.append(
            _Stride(
                index=k,
                start=start,
                duration=duration,
                speed=speed,
                slope0=slope0,
                slope1=slope1,
                warp=warp,
                grf_gain=sigma,
                grf_scale=self._weight * self._grf_reference_mean / impulse_mean,
                moment_gain=vigour * self.params.body_mass * ratio**MOMENT_EXPONENT,
                events=tuple(events),
            )
        )

    def _grf_time_mean(self, slope0: float, slope1: float, warp: float, sigma: float) -> float:
        """Time-mean over a stride of the speed-shaped GRF (in BW), by the midpoint rule.

        Each stride's GRF is scaled so that this mean equals the template's (S1 at its own
        speed): the vertical impulse per stride is then body weight x stride time x S1's
        1.024 (both feet), whatever the speed and stance fraction; only the shape changes.
        """
        grf = self.template.vertical_grf
        n = self.template.size
        total = 0.0
        for k in range(IMPULSE_SAMPLES):
            u = _hermite((k + 0.5) / IMPULSE_SAMPLES, slope0, slope1)[0]
            x = (u + warp * _warp_g(u)[0]) * n
            i = min(max(int(x), 0), n - 1)
            g0 = grf[i] + (x - i) * (grf[i + 1] - grf[i])
            total += g0 * (1.0 + (sigma - 1.0) * (g0 - 1.0))
        return total / IMPULSE_SAMPLES

    def stride_start(self, stride: int) -> float:
        """Time of the heel strike opening a stride [s]."""
        return self._stride(stride).start

    def stride_duration(self, stride: int) -> float:
        """Duration of a stride [s]."""
        return self._stride(stride).duration

    def stride_speed(self, stride: int) -> float:
        """Scheduled speed at the stride's heel strike [m/s] (sets its timing and amplitudes)."""
        return self._stride(stride).speed

    def event_times(self, stride: int) -> dict[Event, float]:
        """Exact times of the stride's HS, FF, MS, HO, TO [s] (for detector benchmarks)."""
        if stride < 0:
            raise WearerParameterError(f"stride must be >= 0, got {stride}")
        return dict(zip(EVENT_ORDER, self._stride(stride).events, strict=True))

    # --- the per-tick query ------------------------------------------------------------------
    def state(self, t: float) -> WearerState:
        """The wearer at time t [s] (t >= 0, non-decreasing across calls; same t -> same state)."""
        if t == self._last_t and self._last_state is not None:
            return self._last_state
        if not t >= self._last_t or not math.isfinite(t) or t < 0.0:
            raise TimeWentBackwardsError(
                f"Wearer.state(t): t must be finite, >= 0 and non-decreasing; got {t!r} after "
                f"{self._last_t!r}"
            )
        st = self._stride(self._k)
        while t >= self._starts[self._k + 1]:
            self._k += 1
            st = self._stride(self._k)
        duration = st.duration
        s = (t - st.start) / duration
        u, du, ddu = _hermite(s, st.slope0, st.slope1)
        g, dg, ddg = _warp_g(u)
        c = st.warp
        p = u + c * g
        u_rate = du / duration
        wp = 1.0 + c * dg
        p_rate = wp * u_rate
        p_acc = c * ddg * u_rate * u_rate + wp * ddu / (duration * duration)

        tpl = self.template
        n = tpl.size
        x = p * n
        i = int(x)
        if i >= n:
            i, x = n - 1, float(n)
        elif i < 0:
            i, x = 0, 0.0
        f = x - i
        h = 1.0 / n

        j = i + 1
        # Cubic Hermite for angle (with its derivative table) and velocity (with the second
        # derivative), so each reported derivative is the time derivative of the value; plain
        # linear interpolation for the rest. Written out: this runs every 1 ms tick.
        f2 = f * f
        f3 = f2 * f
        h00 = 2.0 * f3 - 3.0 * f2 + 1.0
        h10 = (f3 - 2.0 * f2 + f) * h
        h01 = 1.0 - h00
        h11 = (f3 - f2) * h
        v, d1, d2 = tpl.ankle
        a0 = h00 * v[i] + h10 * d1[i] + h01 * v[j] + h11 * d1[j]
        a1 = h00 * d1[i] + h10 * d2[i] + h01 * d1[j] + h11 * d2[j]
        a2 = d2[i] + f * (d2[j] - d2[i])
        v, d1, d2 = tpl.toe
        t0 = h00 * v[i] + h10 * d1[i] + h01 * v[j] + h11 * d1[j]
        t1 = h00 * d1[i] + h10 * d2[i] + h01 * d1[j] + h11 * d2[j]
        t2 = d2[i] + f * (d2[j] - d2[i])
        v = tpl.vertical_grf
        g0 = v[i] + f * (v[j] - v[i])
        v = tpl.ankle_moment
        moment = (v[i] + f * (v[j] - v[i])) * st.moment_gain
        ev = st.events
        e = 4
        while ev[e] > t:
            e -= 1
        # Contact region from the exact event times (HS, FF, MS, HO, TO -> 0, 1, 1, 2, 3).
        region = _REGION_AFTER_EVENT[e]
        if region == 3:
            grf = 0.0
        else:
            grf = max(g0 * (1.0 + (st.grf_gain - 1.0) * (g0 - 1.0)) * st.grf_scale, 0.0)
        cop, heel, fore, toe = contact_split(p, tpl.foot_flat, tpl.heel_off, tpl.toe_off, region)
        event_now = EVENT_ORDER[e]
        event = int(event_now) if ev[e] > self._last_t else int(Event.NONE)
        state = WearerState(
            time=t,
            stride=self._k,
            cycle_percent=100.0 * s,
            stride_time=duration,
            speed=self.params.speed_at(t),
            phase=int(PHASE_AFTER[event_now]),
            event=event,
            ankle_angle=a0,
            ankle_velocity=a1 * p_rate,
            ankle_acceleration=a2 * p_rate * p_rate + a1 * p_acc,
            toe_angle=t0,
            toe_velocity=t1 * p_rate,
            toe_acceleration=t2 * p_rate * p_rate + t1 * p_acc,
            ankle_moment_demand=moment,
            vertical_grf=grf,
            center_of_pressure=cop,
            heel_load=heel * grf,
            forefoot_load=fore * grf,
            toe_load=toe * grf,
        )
        self._last_t = t
        self._last_state = state
        return state

    def joint_torque(
        self,
        joint: str,
        angle: float,
        velocity: float,
        state: WearerState,
        inertia: float | None = None,
    ) -> float:
        """Torque of the wearer on the joint [N m]: I acc_int + K (theta_int - theta) + B (...).

        `inertia` is the total inertia the plant integrates about this joint (wearer limb plus
        device segment) if it differs from `limb_inertia(joint)`: with it, zero device torque
        reproduces the intended motion exactly. Free-limb mode: 0 (no wearer).
        """
        _check_joint(joint)
        if self.params.free_limb:
            return 0.0
        big_i = self._inertia[joint] if inertia is None else inertia
        if joint == "ankle":
            target, target_v, target_a = (
                state.ankle_angle,
                state.ankle_velocity,
                state.ankle_acceleration,
            )
        else:
            target, target_v, target_a = state.toe_angle, state.toe_velocity, state.toe_acceleration
        return (
            big_i * target_a
            + self._stiffness[joint] * (target - angle)
            + self._damping[joint] * (target_v - velocity)
        )


__all__ = [
    "EVENT_ORDER",
    "Phase",
    "Wearer",
    "WearerParams",
    "WearerState",
    "nominal_stride_time",
    "stance_fraction",
]
