"""The SEA force loop, pure: desired spring force -> motor current.

current = feedforward (screw load + friction) + kp e + ki int(e) + kd de/dt,  e = F_des - F_meas.
The feedforward is the current that holds the desired spring force through the ball screw in
steady state: motor torque F lead / (2 pi eta_fwd) when the motor drives the load and
F lead eta_back / (2 pi) when the load back-drives it, plus the motor's friction torque in the
direction of the motor velocity (smoothed by tanh so that it does not chatter at rest). Sign:
+ current drives the motor angle +, which extends the spring, so holding tension needs + current.

The PID corrects the rest: the SEA's own spring-mass resonance is what it has to damp (kd on the
filtered error rate; the desired force is continuous, so there is no derivative kick). The output
is clipped to the tighter of the controller's own current limit and the HAL's limit in force
this tick (thermal derating included); while it is clipped, the integrator only integrates in
the direction that leaves saturation (conditional integration anti-windup), and it is bounded by
`integrator_limit` in any case.

A tension-only spring (the toe's draw springs) gives no force feedback while slack: a force
loop there would integrate, or hold a stale integral, and run the nut off into its end stop.
So while the measured force is below `slack_force` the integral is cleared, and the current is
the feedforward + proportional part (which takes the slack up when tension is asked for, none
when it is not) with motor-velocity damping `slack_damping` bounding the nut's speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ImpedanceError


@dataclass(frozen=True)
class Transmission:
    """What the feedforward needs of the actuator (from the device description)."""

    torque_constant: float  # k_t [N m/A]
    lead: float  # ball-screw lead [m/rev]
    efficiency_forward: float  # motor -> nut [-]
    efficiency_backward: float  # nut -> motor [-]
    friction_torque: float  # motor Coulomb friction [N m]

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("torque_constant", 1e-6, 10.0),
            ("lead", 1e-5, 0.1),
            ("efficiency_forward", 0.01, 1.0),
            ("efficiency_backward", 0.0, 1.0),
            ("friction_torque", 0.0, 10.0),
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and lo <= value <= hi):
                raise ImpedanceError(f"Transmission.{name}: {value!r} outside [{lo:g}, {hi:g}]")

    @property
    def force_per_amp(self) -> float:
        """Nut force per ampere when driving [N/A]."""
        return self.torque_constant * 2.0 * math.pi * self.efficiency_forward / self.lead


@dataclass(frozen=True)
class ForceLoopGains:
    kp: float  # [A/N]
    ki: float  # [A/(N s)]
    kd: float  # [A s/N]
    derivative_cutoff_hz: float  # first-order filter on de/dt [Hz]
    integrator_limit: float  # |ki int(e)| bound [A]
    current_limit: float  # the controller's own set-point bound [A]
    screw_feedforward: float = 1.0  # share of the screw-load feedforward applied [-]
    friction_feedforward: float = 1.0  # share of the friction feedforward applied [-]
    friction_velocity: float = 5.0  # motor speed at which friction feedforward is ~76 % [rad/s]
    slack_force: float = 0.0  # tension-only spring: below this measured force it is slack [N]
    slack_damping: float = 0.0  # while slack: motor-velocity damping [A s/rad]


@dataclass(frozen=True, slots=True)
class ForceLoopTerms:
    force_error: float  # [N]
    p_term: float  # [A]
    i_term: float  # [A]
    d_term: float  # [A]
    feedforward_current: float  # [A]
    current: float  # set-point after limits [A]
    saturated: bool


class ForceLoop:
    def __init__(self, gains: ForceLoopGains, transmission: Transmission) -> None:
        self.gains = gains
        self.transmission = transmission
        self._integral = 0.0  # the integral term itself [A]
        self._last_integral = 0.0
        self._prev_error: float | None = None
        self._rate = 0.0  # filtered de/dt [N/s]

    def hold_integrator(self) -> None:
        """Undo the last tick's integration (its output was not applied)."""
        self._integral = self._last_integral

    def reset(self) -> None:
        self._integral = 0.0
        self._prev_error = None
        self._rate = 0.0

    def feedforward(self, spring_force: float, motor_velocity: float) -> float:
        """Current that holds `spring_force` [N] through the screw, plus friction [A]."""
        tr = self.transmission
        g = self.gains
        arm = tr.lead / (2.0 * math.pi)
        driving = spring_force * motor_velocity >= 0.0
        eta = 1.0 / tr.efficiency_forward if driving else tr.efficiency_backward
        screw = g.screw_feedforward * spring_force * arm * eta / tr.torque_constant
        friction = (
            g.friction_feedforward
            * tr.friction_torque
            * math.tanh(motor_velocity / g.friction_velocity)
            / tr.torque_constant
        )
        return screw + friction

    def update(
        self,
        desired_force: float,
        measured_force: float,
        motor_velocity: float,
        dt: float,
        current_limit: float,
    ) -> ForceLoopTerms:
        """One tick; `current_limit` is the HAL's limit in force this tick [A]."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ImpedanceError(f"force loop dt: must be > 0 s, got {dt!r}")
        g = self.gains
        limit = (
            min(g.current_limit, current_limit) if math.isfinite(current_limit) else g.current_limit
        )
        limit = max(limit, 0.0)
        error = desired_force - measured_force
        if self._prev_error is not None:
            raw_rate = (error - self._prev_error) / dt
            alpha = 1.0 - math.exp(-2.0 * math.pi * g.derivative_cutoff_hz * dt)
            self._rate += alpha * (raw_rate - self._rate)
        self._prev_error = error
        ff = self.feedforward(desired_force, motor_velocity)
        p = g.kp * error
        if g.slack_force > 0.0 and measured_force < g.slack_force:
            self._integral = self._last_integral = 0.0
            self._rate = 0.0
            d = -g.slack_damping * motor_velocity
            unclipped = (ff + p + d) if desired_force > g.slack_force else d
            current = max(-limit, min(limit, unclipped))
            return ForceLoopTerms(
                force_error=error,
                p_term=p if desired_force > g.slack_force else 0.0,
                i_term=0.0,
                d_term=d,
                feedforward_current=ff if desired_force > g.slack_force else 0.0,
                current=current,
                saturated=abs(unclipped) > limit,
            )
        d = g.kd * self._rate
        candidate_integral = self._integral + g.ki * error * dt
        candidate_integral = max(-g.integrator_limit, min(g.integrator_limit, candidate_integral))
        unclipped = ff + p + candidate_integral + d
        saturated = abs(unclipped) > limit
        if saturated and (unclipped > 0.0) == (error > 0.0):
            # Conditional integration: do not wind further into the limit.
            candidate_integral = self._integral
            unclipped = ff + p + candidate_integral + d
        self._last_integral = self._integral
        self._integral = candidate_integral
        current = max(-limit, min(limit, unclipped))
        return ForceLoopTerms(
            force_error=error,
            p_term=p,
            i_term=self._integral,
            d_term=d,
            feedforward_current=ff,
            current=current,
            saturated=saturated,
        )
