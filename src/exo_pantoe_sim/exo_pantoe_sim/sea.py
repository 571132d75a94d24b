"""Series-elastic actuator physics for one joint: current driver, DC motor, ball screw, spring,
linkage (from control's device description) and the joint's own inertia against its load.

Model (docs/device.md, "Plant"):
* Driver: an ideal current loop within its voltage limit. The electrical time constant L/R is
  0.17 ms (ankle) / 0.04 ms (toe), far below the 1 ms tick, so within the limit the winding
  current reaches the set-point in a few tau and is held; outside it the current is what the
  available voltage allows, i = clamp(i_set, (-V_max - k w)/R, (V_max - k w)/R). The energy
  of the inductance (L i^2 / 2) is booked at each change of current. Open circuit (set-point
  None): the bridge is off and no current flows unless the back-EMF exceeds the bus plus two
  diode drops (the freewheel diodes then conduct into the battery).
  Driver loss 2 R_on i^2 + f_pwm t_sw V_bus |i| + P_q (enabled) or 2 V_d |i| (diodes).
* Rotor: J w' = k_M i - friction - screw friction + spring load reflected through the screw.
  Coulomb friction with stiction (implicit, so the rotor can rest), viscous friction.
* Ball screw: forward efficiency when the motor drives the load, backward efficiency when the
  load drives the motor; self-locking = backward efficiency 0 (the load alone cannot move it).
  Both are a Coulomb-like friction whose level is proportional to the transmitted force.
* Spring + linkage: U = k x^2 / 2 with x = X(joint angle, nut) (tension only: k max(x, 0)^2 / 2).
* Joint: I theta'' = tau_device + tau_load + tau_stops, with tau_load a linear impedance set
  per tick (the wearer's, or none for a free limb) and penalty stops just past the range of
  motion. Rigid plate: the joint is locked (theta = 0).
Integration: `substeps` equal substeps per write, each an implicit midpoint step solved by
fixed-point iteration (`iterations` force evaluations, from an extrapolated guess). The spring
uses a discrete gradient (force = energy difference / deflection difference between the exact
ends of the substep, gradient corrected so grad . dq = dx), the stops a force continuous in the
guess, so the work of every force is exactly its change of energy or its loss, up to the fixed
point's residual: `last_energy` holds the terms of the last write and
tests/sim/test_sea_energy.py checks that they close. Plain floats + math in the step: a numpy
call per substep would cost more than the whole physics.

External-joint mode (`PlantOptions.external_joint`, the dynamic wearer: MuJoCo integrates the
joint): the plant has no joint inertia, joint load or range stops of its own. Per MuJoCo substep
h the torque applied is `device_torque()` at the substep's start: MuJoCo's semi-implicit Euler
gives a force as a kick at the start position (v1 = v0 + h a(q0), q1 = q0 + h v1), and a torque
taken further along the substep's path (e.g. at the midpoint predicted from angle and velocity)
is that much late, which makes the coupled joint first-order in h (docs/wearer.md, "Device
coupling", measured). After MuJoCo has stepped, `step_external` integrates rotor, screw and
electrics (the same loop as above, the joint on MuJoCo's straight line from its old to its new
angle) and books `joint_work` = applied torque x h x the mid-step velocity (v0 + v1) / 2 (what
the kick gave the joint's kinetic energy), `d_transit` (the half of the spring's work on this
drift that the next kick's booking carries: next torque x (q1 - q0) / 2, change of) and
`coupling` = the spring's work on the realised path - joint_work - d_transit, so the books
still close; what remains in `coupling` is small per substep (measured: docs/wearer.md). The
rotor's reflected inertia is in this plant only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from exo_pantoe_control.device import AnkleGuideBar, JointDescription, ToeLever
from exo_pantoe_sim.sea_energy import ZERO_ENERGY, EnergyTerms
from exo_pantoe_sim.sea_errors import PlantError

TWO_PI = 2.0 * math.pi
__all__ = [
    "FREE_LIMB",
    "ZERO_ENERGY",
    "EnergyTerms",
    "JointLoad",
    "PlantOptions",
    "SeaPlant",
]


class JointLoad(NamedTuple):
    """Linear impedance acting on the joint during one write:
    tau = torque + stiffness (angle_ref + velocity_ref t - theta) + damping (velocity_ref - omega),
    t from the start of the write (the reference moves on at its velocity; the wearer's
    `joint_torque` is this form, with torque = inertia x intended acceleration)."""

    stiffness: float = 0.0  # [N m/rad]
    damping: float = 0.0  # [N m s/rad]
    angle_ref: float = 0.0  # [rad]
    velocity_ref: float = 0.0  # [rad/s]
    torque: float = 0.0  # feedforward [N m]


FREE_LIMB = JointLoad()
# Stop damping ramps in over this penetration (a continuous force: see SeaPlant.step)
END_STOP_DAMPING_DEPTH = 2.0e-4  # ball-screw end stops [m]
STOP_DAMPING_DEPTH = math.radians(0.5)  # joint range-of-motion stops [rad]


@dataclass(frozen=True)
class PlantOptions:
    """Joint-side options of one SEA plant."""

    limb_inertia: float  # inertia about the joint (device segment + wearer limb) [kg m^2]
    locked: bool = False  # rigid plate: the joint is held at `locked_angle`
    locked_angle: float = 0.0  # [rad]
    stop_margin: float = math.radians(5.0)  # penalty stops this far past the range of motion
    stop_stiffness: float = 50.0  # [N m/rad]
    stop_damping: float = 0.5  # [N m s/rad], ramps in over STOP_DAMPING_DEPTH of penetration
    ambient_temperature: float = 298.15  # [K]
    end_stop_stiffness: float = 5.0e4  # ball-screw end bumpers at the nut travel limits [N/m]
    end_stop_damping_ratio: float = 0.3  # of the rotor against the end stop [-]
    # The joint is integrated outside (MuJoCo): limb_inertia must be 0, no load, no stops,
    # not locked (a rigid plate is then a weld in the body model).
    external_joint: bool = False


class SeaPlant:
    """One joint's SEA. Mutable state is public (read it, do not write it between steps)."""

    def __init__(self, joint: JointDescription, options: PlantOptions) -> None:
        if options.external_joint:
            if options.limb_inertia != 0.0:
                raise PlantError(
                    f"{joint.name}.limb_inertia must be 0 with external_joint (the joint's "
                    f"inertia is the body model's), got {options.limb_inertia}"
                )
            if options.locked:
                raise PlantError(
                    f"{joint.name}.locked must be False with external_joint (lock the joint "
                    "in the body model)"
                )
        elif not options.limb_inertia > 0.0:
            raise PlantError(
                f"{joint.name}.limb_inertia must be > 0 kg m^2, got {options.limb_inertia}"
            )
        self.joint = joint
        self.options = options
        m = joint.motor
        d = joint.driver
        link = joint.linkage
        self._ankle = isinstance(link, AnkleGuideBar)
        if isinstance(link, AnkleGuideBar):
            self._g = (link.La, link.theta_3, link.slider_home, link.rest, 0.0)
        elif isinstance(link, ToeLever):
            self._g = (
                link.lever_length,
                link.lever_angle_at_zero,
                link.anchor_distance,
                link.rest,
                link.anchor_height,
            )
        else:  # pragma: no cover - the description only has these two
            raise PlantError(f"{joint.name}: unknown linkage {type(link).__name__}")
        self._k = joint.spring_stiffness
        self._tension_only = joint.tension_only
        self._ratio = joint.lead / TWO_PI
        self._kt = m.torque_constant
        self._R = m.resistance
        self._L = m.inductance
        self._J = m.rotor_inertia
        self._fc = m.friction_torque
        self._b = m.viscous_friction
        self._fwd_loss = 1.0 / joint.screw_efficiency_forward - 1.0
        self._back_loss = 1.0 - joint.backward_efficiency
        self._vbus = d.bus_voltage
        self._vmax = d.max_voltage
        self._vdiode = d.bus_voltage + 2.0 * d.diode_drop
        self._ron2 = 2.0 * d.on_resistance
        self._ksw = d.pwm_frequency * d.switching_time * d.bus_voltage
        self._pq = d.quiescent_power
        self._vd2 = 2.0 * d.diode_drop
        self._external = options.external_joint
        self._I = 1.0 if options.external_joint else options.limb_inertia  # unused if external
        # external mode: the joint's end angle and velocity of the substep being integrated,
        # and the work in transit (EnergyTerms.d_transit)
        self._ext_end = (0.0, 0.0)
        self.work_in_transit = 0.0  # [J]
        self._stop_lo = joint.angle_min - options.stop_margin
        self._stop_hi = joint.angle_max + options.stop_margin
        self._nut_lo = joint.nut_min
        self._nut_hi = joint.nut_max
        # end stop as a rotor-side spring: k_nut (lead / 2 pi)^2 [N m/rad], with damping
        self._k_end = options.end_stop_stiffness * self._ratio**2
        self._c_end = 2.0 * options.end_stop_damping_ratio * math.sqrt(self._k_end * self._J)
        self._tau_th = m.thermal_time_constant
        self._rth = m.thermal_resistance
        # the options the step reads, as plain attributes (the options are frozen)
        self._locked = options.locked
        self._ks = options.stop_stiffness
        self._bs = options.stop_damping
        self._ambient = options.ambient_temperature
        # exp(-dt / tau_th) of the winding model for the last dt (the same every tick)
        self._thermal_decay_dt = math.nan
        self._thermal_decay = math.nan
        self.substeps = 1
        self.iterations = 2  # force evaluations per substep (implicit-midpoint fixed point)
        self._dw = (0.0, 0.0)  # velocity changes of the last substep (the next first guess)
        # The linkage partials at the last (joint angle, motor angle) asked for, keyed by the
        # float objects themselves: the end state of a step is asked for four times (its energy,
        # the sensors, the device torque, the next step's start), and a write to the public
        # state is a new object, so it can never hit a stale entry.
        self._partials_qj: float | None = None
        self._partials_qm: float | None = None
        self._partials_val = (0.0, 0.0, 0.0)
        # `_energy` at the last (joint angle, motor angle), the same way: a step's end energy
        # is its successor's start energy.
        self._energy_key: tuple[float, float] | None = None
        self._energy_val = 0.0
        # state
        self.motor_angle = 0.0  # [rad], true (no encoder offset)
        self.motor_velocity = 0.0  # [rad/s]
        self.current = 0.0  # winding current at the end of the last write [A]
        self.joint_angle = options.locked_angle if options.locked else 0.0  # [rad]
        self.joint_velocity = 0.0  # [rad/s]
        self.winding_temperature = options.ambient_temperature  # [K]
        # outputs of the last write
        self.last_energy = ZERO_ENERGY
        self.last_motor_voltage = 0.0  # mean winding voltage [V]
        self.last_bus_current = 0.0  # mean battery current [A]
        self.last_mean_current = 0.0  # mean winding current [A]
        self.last_load_torque = 0.0  # mean load (wearer) torque on the joint [N m]
        self.last_device_torque = 0.0  # mean device torque on the joint [N m]
        # `_advance`'s constants in one tuple: one unpack per call instead of ~40 attribute
        # look-ups (the step runs twice per tick with the dynamic wearer)
        self._step_constants = (
            self._k,
            self._tension_only,
            self._ratio,
            self._kt,
            self._R,
            self._L,
            self._J,
            self._fc,
            self._b,
            self._fwd_loss,
            self._back_loss,
            self._vmax,
            self._I,
            self._locked,
            self._external,
            self._stop_lo,
            self._stop_hi,
            self._ks,
            self._bs,
            *self._g,
            self._ankle,
            self._nut_lo,
            self._nut_hi,
            self._k_end,
            self._c_end,
            self._vdiode,
            self._ron2,
            self._ksw,
            self._pq,
            self._vd2,
        )

    # ---- set-up ---------------------------------------------------------------------------
    def reset(self, joint_angle: float, motor_angle: float | None = None) -> None:
        """Put the joint at rest at `joint_angle`; the motor where the spring is relaxed
        (or at `motor_angle`)."""
        if self.options.locked:
            joint_angle = self.options.locked_angle
        if motor_angle is None:
            motor_angle = self.joint.motor_angle_for_nut(
                self.joint.nut_for_zero_deflection(joint_angle)
            )
        self.joint_angle = joint_angle
        self.motor_angle = motor_angle
        self.joint_velocity = 0.0
        self.motor_velocity = 0.0
        self.current = 0.0
        self._dw = (0.0, 0.0)
        self.work_in_transit = 0.0

    def frequency_bound(self, load_stiffness: float = 0.0) -> float:
        """Upper bound of the plant's angular frequencies [rad/s] over the range of motion:
        lambda_max(M^-1 K) <= trace(M^-1 K) = w_motor^2 + w_joint^2, with the spring (and the
        engaged end stop) against the rotor, and spring + load + stops against the joint."""
        joint = self.joint
        k = self._k
        w2_max = 0.0
        for n in range(11):
            theta = joint.angle_min + (joint.angle_max - joint.angle_min) * n / 10.0
            nut = joint.nut_for_zero_deflection(theta)
            _, dx_dth, dx_dnut = joint.linkage.partials(theta, nut)
            km = k * (dx_dnut * self._ratio) ** 2 + self._k_end
            kj = k * dx_dth * dx_dth + abs(load_stiffness) + self.options.stop_stiffness
            joint_free = not (self.options.locked or self._external)
            w2 = km / self._J + (kj / self._I if joint_free else 0.0)
            w2_max = max(w2_max, w2)
        return math.sqrt(w2_max)

    def choose_substeps(self, dt: float, load_stiffness: float = 0.0, omega_h: float = 0.5) -> int:
        """Set `substeps` so that omega_max h <= omega_h (the fixed point contracts by about
        (omega h / 2)^2 per evaluation; the midpoint rule's phase error at 0.5 is about 1 %).
        Returns the count."""
        self.substeps = max(1, math.ceil(self.frequency_bound(load_stiffness) * dt / omega_h))
        return self.substeps

    def _partials(self, qj: float, qm: float) -> tuple[float, float, float]:
        """`linkage.partials(qj, ratio * qm)`, remembered for the last (qj, qm) objects."""
        if self._partials_qj is qj and self._partials_qm is qm:
            return self._partials_val
        val = self.joint.linkage.partials(qj, self._ratio * qm)
        self._partials_qj = qj
        self._partials_qm = qm
        self._partials_val = val
        return val

    def spring_deflection(self) -> float:
        """True spring deflection now [m]."""
        return self._partials(self.joint_angle, self.motor_angle)[0]

    def spring_energy(self) -> float:
        """Energy stored in the spring now [J]."""
        x = self.spring_deflection()
        if self._tension_only and x < 0.0:
            return 0.0
        return 0.5 * self._k * x * x

    def device_torque(self) -> float:
        """Device torque on the joint now [N m]."""
        x, dx_dth, _ = self._partials(self.joint_angle, self.motor_angle)
        f = 0.0 if (self._tension_only and x < 0.0) else self._k * x
        return -f * dx_dth

    # ---- external joint (MuJoCo integrates it) -----------------------------------------------
    def step_external(
        self,
        current: float | None,
        h: float,
        joint_angle: float,
        joint_velocity: float,
        applied_torque: float,
    ) -> None:
        """External-joint mode: the joint went to (joint_angle, joint_velocity) over the last h
        seconds under `applied_torque` (`device_torque()` at the substep's start); integrate
        rotor, screw and electrics over that motion (`substeps` substeps) and book the work
        (module docstring)."""
        if not self._external:
            raise PlantError(f"{self.joint.name}: step_external needs external_joint=True")
        if not h > 0.0:
            raise PlantError(f"{self.joint.name}: step_external h must be > 0 s, got {h}")
        q0 = self.joint_angle
        w0 = self.joint_velocity
        self._ext_end = (joint_angle, joint_velocity)
        battery, losses, copper, fric, screw, work, d_spring, d_rotor, d_ind = self._advance(
            current, h, FREE_LIMB
        )
        booked = applied_torque * 0.5 * h * (w0 + joint_velocity)
        transit = 0.5 * self.device_torque() * (joint_angle - q0)
        d_transit = transit - self.work_in_transit
        self.work_in_transit = transit
        self.last_energy = EnergyTerms(
            battery,
            losses,
            copper,
            fric,
            screw,
            booked,
            d_spring,
            d_rotor,
            d_ind,
            work - booked - d_transit,
            d_transit,
        )
        self.last_device_torque = applied_torque

    # ---- the step -------------------------------------------------------------------------
    def step(self, current: float | None, dt: float, load: JointLoad = FREE_LIMB) -> None:
        """Hold the current set-point (None = open circuit) for dt seconds."""
        if self._external:
            raise PlantError(f"{self.joint.name}: an external-joint plant steps with step_external")
        self.last_energy = EnergyTerms(*self._advance(current, dt, load))

    def _advance(
        self, current: float | None, dt: float, load: JointLoad
    ) -> tuple[float, float, float, float, float, float, float, float, float]:
        """Integrate over dt; returns the write's EnergyTerms up to d_inductance."""
        n = self.substeps
        iters = self.iterations
        h = dt / n
        hh = 0.5 * h
        # constants into locals (attribute look-ups dominate CPython's cost here)
        (
            k,
            tension_only,
            ratio,
            kt,
            R,
            Lw,
            J,
            fc,
            b,
            fwd_loss,
            back_loss,
            vmax,
            I,
            locked,
            external,
            stop_lo,
            stop_hi,
            ks,
            bs,
            g0,
            g1,
            g2,
            x_rest,
            g4,
            ankle,
            nut_lo,
            nut_hi,
            k_end,
            c_end,
            vdiode,
            ron2,
            ksw,
            pq,
            vd2,
        ) = self._step_constants
        Kl, Bl, th_ref, w_ref, tau_ff = load
        th_ref += hh * w_ref  # the reference moves on at its velocity over the write
        F = q_m = tau_dev = f_applied = cap = cap_screw = tau_static = damp = 0.0
        bm = b
        wm1 = wm = self.motor_velocity
        wj1 = wj = self.joint_velocity
        dwm, dwj = self._dw
        dth_ref = h * w_ref
        # bridge
        enabled = current is not None
        i_set = 0.0 if current is None else current

        qm = self.motor_angle
        wm = self.motor_velocity
        qj = self.joint_angle
        wj = self.joint_velocity
        v_ext = 0.0
        if external:  # the joint on a straight line to its given end angle
            v_ext = (self._ext_end[0] - qj) / dt
            wj = wj1 = v_ext
            dwj = 0.0
        i_prev = self.current
        i0 = i_prev
        e_spring0 = self._energy(qj, qm)
        ke0 = 0.5 * J * wm * wm

        cos = math.cos
        sin = math.sin
        sqrt = math.sqrt
        g00 = g0 * g0
        g0x2 = 2.0 * g0
        # the spring's exact deflection at the start (linkage geometry, value only)
        nut = ratio * qm
        if ankle:
            L = g2 + nut
            x0 = sqrt(g00 + L * L - g0x2 * L * cos(qj + g1)) - x_rest
        else:
            beta = g1 + qj
            x0 = math.hypot(g0 * cos(beta) + g2 + nut, g0 * sin(beta) - g4) - x_rest
        last_it = iters - 1
        copper = em = fric = screw = work = vsum = isum = losses = tload = tdev = 0.0
        for _ in range(n):
            # current this substep: ideal loop inside the voltage limit
            emf = kt * wm
            if enabled:
                lo = (-vmax - emf) / R
                hi = (vmax - emf) / R
                i = lo if i_set < lo else (hi if i_set > hi else i_set)
            elif emf > vdiode:
                i = -(emf - vdiode) / R
            elif emf < -vdiode:
                i = -(emf + vdiode) / R
            else:
                i = 0.0
            # Implicit midpoint: forces at the midpoint of the substep, found by fixed-point
            # iteration from the explicit (Verlet) guess; the last pass books the work.
            wm1 = wm + dwm  # guess: the velocity change of the previous substep
            wj1 = wj + dwj
            for it in range(iters):
                pm = wm1
                pj = wj1
                dqm = hh * (wm + wm1)  # displacement over the substep (current guess)
                dqj = hh * (wj + wj1)
                qm_h = qm + 0.5 * dqm
                qj_h = qj + 0.5 * dqj
                nut = ratio * qm_h
                if ankle:
                    L = g2 + nut
                    phi = qj_h + g1
                    c = cos(phi)
                    Lc = sqrt(g00 + L * L - g0x2 * L * c)
                    dx_dth = g0 * L * sin(phi) / Lc
                    dx_dm = (L - g0 * c) / Lc * ratio
                else:
                    beta = g1 + qj_h
                    cb = cos(beta)
                    sb = sin(beta)
                    a = g2 + nut
                    ddx = g0 * cb + a
                    ell = sqrt(ddx * ddx + (g0 * sb - g4) ** 2)
                    dx_dth = g0 * (-a * sb - g4 * cb) / ell
                    dx_dm = ddx / ell * ratio
                # Discrete gradient (Gonzalez): with x0, x1 the exact deflections at the ends
                # of the substep, F = (P(x1) - P(x0)) / (x1 - x0) and the gradient corrected
                # so that grad . dq = x1 - x0; then the spring's work on rotor and joint is
                # exactly its loss of energy, across the slack/taut kink too.
                q1j = qj + dqj
                if ankle:
                    L1 = g2 + ratio * (qm + dqm)
                    x1 = sqrt(g00 + L1 * L1 - g0x2 * L1 * cos(q1j + g1)) - x_rest
                else:
                    b1 = g1 + q1j
                    e1 = g0 * cos(b1) + g2 + ratio * (qm + dqm)
                    f1 = g0 * sin(b1) - g4
                    x1 = sqrt(e1 * e1 + f1 * f1) - x_rest
                dx = x1 - x0
                nq = dqm * dqm + dqj * dqj
                if nq > 1e-30:
                    corr = (dx - dx_dth * dqj - dx_dm * dqm) / nq
                    dx_dth += corr * dqj
                    dx_dm += corr * dqm
                if not tension_only or (x0 >= 0.0 and x1 >= 0.0):
                    F = 0.5 * k * (x0 + x1)
                elif x0 <= 0.0 and x1 <= 0.0:
                    F = 0.0
                else:
                    xp = x0 if x0 > x1 else x1
                    F = 0.5 * k * xp * xp / abs(dx)
                q_m = -F * dx_dm  # spring torque on the rotor through an ideal screw
                tau_dev = -F * dx_dth  # device torque on the joint
                # ball-screw end stops (elastic on the rotor side, damped): rarely engaged.
                # Discrete gradient between the exact nut positions at the substep's ends.
                bm = b
                q_end = 0.0
                n0 = ratio * qm
                n1 = 2.0 * nut - n0
                if n0 < nut_lo or n1 < nut_lo or n0 > nut_hi or n1 > nut_hi:
                    # damping grows with penetration (continuous, so the fixed point does
                    # not flip between "in" and "out" of the stop)
                    pen = nut_lo - nut if nut < nut_lo else (nut - nut_hi if nut > nut_hi else 0.0)
                    bm = b + c_end * (
                        pen / END_STOP_DAMPING_DEPTH if pen < END_STOP_DAMPING_DEPTH else 1.0
                    )
                    dn = n1 - n0
                    if abs(dn) > 1e-15:
                        q_end = -(self._end_energy(n1) - self._end_energy(n0)) / dn * ratio
                    elif nut < nut_lo:
                        q_end = k_end * (nut_lo - nut) / ratio
                    else:
                        q_end = k_end * (nut_hi - nut) / ratio
                # rotor: viscous friction at the mean velocity, implicit Coulomb (stiction)
                A = J + hh * bm
                B = J * wm + h * (kt * i + q_m + q_end - 0.5 * bm * wm)
                sgn = 1.0 if B > 0.0 else -1.0
                cap_screw = (back_loss if sgn * q_m > 0.0 else fwd_loss) * (
                    q_m if q_m > 0.0 else -q_m
                )
                cap = fc + cap_screw
                hcap = h * cap
                if -hcap <= B <= hcap:
                    wm1 = 0.0
                    f_applied = B / h
                else:
                    wm1 = (B - h * cap * sgn) / A
                    f_applied = cap * sgn
                # joint: load damping and stop damping at the mean velocity (implicit)
                if external:
                    wj1 = v_ext
                    tau_static = 0.0
                    damp = 0.0
                elif locked:
                    wj1 = 0.0
                    tau_static = 0.0
                    damp = 0.0
                else:
                    tau_static = tau_ff + Kl * (th_ref - qj_h) + Bl * w_ref
                    damp = Bl
                    if qj_h < stop_lo:
                        pen = stop_lo - qj_h
                        tau_static += ks * pen
                        damp += bs * (pen / STOP_DAMPING_DEPTH if pen < STOP_DAMPING_DEPTH else 1.0)
                    elif qj_h > stop_hi:
                        pen = qj_h - stop_hi
                        tau_static -= ks * pen
                        damp += bs * (pen / STOP_DAMPING_DEPTH if pen < STOP_DAMPING_DEPTH else 1.0)
                    wj1 = (I * wj + h * (tau_dev + tau_static - 0.5 * damp * wj)) / (I + hh * damp)
                # converged: the guess moved the midpoint by < 0.1 % of the velocity change
                if (
                    0 < it < last_it
                    and abs(wm1 - pm) <= 1e-3 * abs(wm1 - wm) + 1e-9
                    and abs(wj1 - pj) <= 1e-3 * abs(wj1 - wj) + 1e-9
                ):
                    break
            th_ref += dth_ref
            wm_avg = 0.5 * (wm + wm1)
            wj_avg = 0.5 * (wj + wj1)
            if cap > 0.0:
                screw_part = f_applied * cap_screw / cap
                screw += h * screw_part * wm_avg
                fric += h * (f_applied - screw_part) * wm_avg
            fric += h * bm * wm_avg * wm_avg
            em += h * kt * i * wm_avg
            work += h * tau_dev * wj_avg
            tload += tau_static - damp * wj_avg
            tdev += tau_dev
            qm += h * wm_avg
            qj += h * wj_avg
            # exact deflection at the substep's end: the next discrete gradient starts here
            if ankle:
                L1 = g2 + ratio * qm
                x0 = sqrt(g00 + L1 * L1 - g0x2 * L1 * cos(qj + g1)) - x_rest
            else:
                b1 = g1 + qj
                e1 = g0 * cos(b1) + g2 + ratio * qm
                f1 = g0 * sin(b1) - g4
                x0 = sqrt(e1 * e1 + f1 * f1) - x_rest
            dwm = wm1 - wm
            dwj = wj1 - wj
            wm = wm1
            wj = wj1
            # electrical books of this substep
            copper += h * R * i * i
            vsum += h * (R * i + kt * wm_avg)
            isum += h * i
            ai = abs(i)
            if enabled:
                losses += h * (ron2 * i * i + ksw * ai + pq)
            else:
                losses += h * vd2 * ai
            i_prev = i

        if external:  # the joint's end state is the body model's, exactly
            qj, wj = self._ext_end
        self.motor_angle = qm
        self.motor_velocity = wm
        self._dw = (dwm, dwj)
        self.joint_angle = qj
        self.joint_velocity = wj
        self.current = i_prev
        d_ind = 0.5 * Lw * (i_prev * i_prev - i0 * i0)
        d_spring = self._energy(qj, qm) - e_spring0
        d_rotor = 0.5 * J * wm * wm - ke0
        battery = losses + copper + em + d_ind
        self.last_motor_voltage = (vsum + Lw * (i_prev - i0)) / dt
        self.last_bus_current = battery / (self._vbus * dt)
        self.last_mean_current = isum / dt
        self.last_load_torque = tload / n
        self.last_device_torque = tdev / n
        # one-node winding temperature, exact for constant copper loss over dt
        t_inf = self._ambient + self._rth * copper / dt
        if dt != self._thermal_decay_dt:
            self._thermal_decay = math.exp(-dt / self._tau_th)
            self._thermal_decay_dt = dt
        self.winding_temperature = t_inf + (self.winding_temperature - t_inf) * self._thermal_decay
        return battery, losses, copper, fric, screw, work, d_spring, d_rotor, d_ind

    def _energy(self, qj: float, qm: float) -> float:
        """Elastic energy: the spring plus the ball-screw end stop if it is engaged
        (remembered for the last (qj, qm) objects, like `_partials`)."""
        key = self._energy_key
        if key is not None and key[0] is qj and key[1] is qm:
            return self._energy_val
        x = self._partials(qj, qm)[0]
        e = 0.0 if (self._tension_only and x < 0.0) else 0.5 * self._k * x * x
        e += self._end_energy(self._ratio * qm)
        self._energy_key = (qj, qm)
        self._energy_val = e
        return e

    def _end_energy(self, nut: float) -> float:
        """Energy in the ball-screw end stops at this nut position [J]."""
        if nut < self._nut_lo:
            return 0.5 * self.options.end_stop_stiffness * (self._nut_lo - nut) ** 2
        if nut > self._nut_hi:
            return 0.5 * self.options.end_stop_stiffness * (nut - self._nut_hi) ** 2
        return 0.0
