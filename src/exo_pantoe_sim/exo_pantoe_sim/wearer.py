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

import math
import random
from dataclasses import dataclass
from typing import NamedTuple

from exo_pantoe_control.gait_phase.events import PHASE_AFTER, Event, Phase
from exo_pantoe_sim.foot import contact_split
from exo_pantoe_sim.gait_data import REFERENCE_SPEED, TOE_OFF, GaitTemplate, load_template
from exo_pantoe_sim.stride_timing import WARP_LIMIT, hermite, solve_monotone, warp_g
from exo_pantoe_sim.wearer_errors import TimeWentBackwardsError, WearerParameterError
from exo_pantoe_sim.wearer_params import (
    GRF_DEVIATION_EXPONENT,
    GRF_GAIN_RANGE,
    JOINT_NAMES,
    MOMENT_EXPONENT,
    WearerParams,
    check_joint,
    nominal_stride_time,
    stance_fraction,
)

GRAVITY = 9.80665  # m/s^2
EVENT_ORDER = (Event.HS, Event.FF, Event.MS, Event.HO, Event.TO)
STRIDE_Z_CLIP = 3.0  # stride-time and amplitude draws are clipped to +-3 SD
IMPULSE_SAMPLES = 400  # samples per stride for the vertical-impulse normalisation


class WearerState(NamedTuple):
    """The wearer at one instant. Angles in rad (ankle + = plantarflexion, toe + = toe
    dorsiflexion), moments in N m (+ plantarflexor), forces in N (+ = load).

    A NamedTuple (immutable, like the sim's other per-tick records JointLoad and EnergyTerms):
    built every 1 ms tick, it costs a quarter of a frozen dataclass, which sets each of its 19
    fields through object.__setattr__."""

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
# The same index -> the event and the phase it opens, as the plain ints WearerState carries
# (int() of an IntEnum member costs more than the look-up; this runs every tick).
_EVENT_INT = tuple(int(e) for e in EVENT_ORDER)
_PHASE_INT_AFTER = tuple(int(PHASE_AFTER[e]) for e in EVENT_ORDER)
_NO_EVENT = int(Event.NONE)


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
        u_stance = hermite(stance, slope0, slope1)[0]
        warp = (TOE_OFF - u_stance) / warp_g(u_stance)[0]
        warp = max(-WARP_LIMIT, min(WARP_LIMIT, warp))
        ratio = speed / REFERENCE_SPEED
        z = max(-STRIDE_Z_CLIP, min(STRIDE_Z_CLIP, self._rng_amplitude.gauss(0.0, 1.0)))
        vigour = 1.0 + self.params.amplitude_cv * z
        sigma = vigour * ratio**GRF_DEVIATION_EXPONENT
        sigma = min(max(sigma, GRF_GAIN_RANGE[0]), GRF_GAIN_RANGE[1])
        impulse_mean = self._grf_time_mean(slope0, slope1, warp, sigma)
        events = []
        for p_event in self._template_events:
            u_event = solve_monotone(
                lambda u: (u + warp * warp_g(u)[0], 1.0 + warp * warp_g(u)[1]), p_event
            )
            s_event = solve_monotone(lambda s: hermite(s, slope0, slope1)[:2], u_event)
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
            u = hermite((k + 0.5) / IMPULSE_SAMPLES, slope0, slope1)[0]
            x = (u + warp * warp_g(u)[0]) * n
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
        u, du, ddu = hermite(s, st.slope0, st.slope1)
        g, dg, ddg = warp_g(u)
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
        event = _EVENT_INT[e] if ev[e] > self._last_t else _NO_EVENT
        state = WearerState(
            time=t,
            stride=self._k,
            cycle_percent=100.0 * s,
            stride_time=duration,
            speed=self.params.speed_at(t),
            phase=_PHASE_INT_AFTER[e],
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
        check_joint(joint)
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
    "JOINT_NAMES",
    "Phase",
    "Wearer",
    "WearerParams",
    "WearerState",
    "nominal_stride_time",
    "stance_fraction",
]
