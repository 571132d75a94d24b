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
tests/sim/test_sea_energy.py checks that they close. The substep loop is compiled
(`sea_kernel.advance`, numba, IEEE semantics): this class validates, keeps the state as Python
floats and calls it once per write (a numpy call per substep would cost more than the physics).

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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

from exo_pantoe_control.device import AnkleGuideBar, JointDescription, ToeLever
from exo_pantoe_sim import sea_kernel
from exo_pantoe_sim.sea_energy import ZERO_ENERGY, EnergyTerms
from exo_pantoe_sim.sea_errors import PlantError
from exo_pantoe_sim.sea_kernel import Params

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
_NOT_EXTERNAL = (0.0, 0.0, 0.0)  # SeaPlant._advance's joint end and torque, unused


@dataclass(frozen=True)
class PlantOptions:
    """Joint-side options of one SEA plant."""

    limb_inertia: float  # inertia about the joint (device segment + wearer limb) [kg m^2]
    locked: bool = False  # rigid plate: the joint is held at `locked_angle`
    locked_angle: float = 0.0  # [rad]
    stop_margin: float = math.radians(5.0)  # penalty stops this far past the range of motion
    stop_stiffness: float = 50.0  # [N m/rad]
    # [N m s/rad], ramps in over sea_kernel.STOP_DAMPING_DEPTH of penetration
    stop_damping: float = 0.5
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
        if isinstance(link, AnkleGuideBar):
            g = (link.La, link.theta_3, link.slider_home, link.rest, 0.0)
        elif isinstance(link, ToeLever):
            g = (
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
        self._J = m.rotor_inertia
        self._external = options.external_joint
        self._I = 1.0 if options.external_joint else options.limb_inertia  # unused if external
        # external mode: the work in transit (EnergyTerms.d_transit)
        self.work_in_transit = 0.0  # [J]
        # end stop as a rotor-side spring: k_nut (lead / 2 pi)^2 [N m/rad], with damping
        self._k_end = options.end_stop_stiffness * self._ratio**2
        # the compiled step's parameters (sea_kernel.NAMES)
        self._params = sea_kernel.pack(
            k=self._k,
            tension_only=self._tension_only,
            ratio=self._ratio,
            kt=m.torque_constant,
            R=m.resistance,
            Lw=m.inductance,
            J=self._J,
            fc=m.friction_torque,
            b=m.viscous_friction,
            fwd_loss=1.0 / joint.screw_efficiency_forward - 1.0,
            back_loss=1.0 - joint.backward_efficiency,
            vmax=d.max_voltage,
            I=self._I,
            locked=options.locked,
            external=options.external_joint,
            stop_lo=joint.angle_min - options.stop_margin,
            stop_hi=joint.angle_max + options.stop_margin,
            ks=options.stop_stiffness,
            bs=options.stop_damping,
            g0=g[0],
            g1=g[1],
            g2=g[2],
            x_rest=g[3],
            g4=g[4],
            ankle=isinstance(link, AnkleGuideBar),
            nut_lo=joint.nut_min,
            nut_hi=joint.nut_max,
            k_nut_end=options.end_stop_stiffness,
            k_end=self._k_end,
            c_end=2.0 * options.end_stop_damping_ratio * math.sqrt(self._k_end * self._J),
            vbus=d.bus_voltage,
            vdiode=d.bus_voltage + 2.0 * d.diode_drop,
            ron2=2.0 * d.on_resistance,
            ksw=d.pwm_frequency * d.switching_time * d.bus_voltage,
            pq=d.quiescent_power,
            vd2=2.0 * d.diode_drop,
            ambient=options.ambient_temperature,
            rth=m.thermal_resistance,
        )
        self._tau_th = m.thermal_time_constant
        # exp(-dt / tau_th) of the winding model for the last dt (the same every tick)
        self._thermal_decay_dt = math.nan
        self._thermal_decay = math.nan
        self.substeps = 1
        self.iterations = 2  # force evaluations per substep (implicit-midpoint fixed point)
        self._dw = (0.0, 0.0)  # velocity changes of the last substep (the next first guess)
        # The linkage partials at the last (joint angle, motor angle) asked for, keyed by the
        # float objects themselves: a write leaves its end state's partials here (the sensors
        # and the device torque ask for them), and a write to the public state is a new
        # object, so it can never hit a stale entry.
        self._partials_qj: float | None = None
        self._partials_qm: float | None = None
        self._partials_val = (0.0, 0.0, 0.0)
        self._partials_tau = 0.0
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
        x, dx_dth, _ = val
        f = 0.0 if (self._tension_only and x < 0.0) else self._k * x
        self._partials_qj = qj
        self._partials_qm = qm
        self._partials_val = val
        self._partials_tau = -f * dx_dth  # the device torque there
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
        self._partials(self.joint_angle, self.motor_angle)
        return self._partials_tau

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
        self._advance(current, h, FREE_LIMB, (joint_angle, joint_velocity, applied_torque))

    # ---- the step -------------------------------------------------------------------------
    def step(self, current: float | None, dt: float, load: JointLoad = FREE_LIMB) -> None:
        """Hold the current set-point (None = open circuit) for dt seconds."""
        if self._external:
            raise PlantError(f"{self.joint.name}: an external-joint plant steps with step_external")
        self._advance(current, dt, load, _NOT_EXTERNAL)

    def kernel_arguments(
        self,
        current: float | None,
        dt: float,
        load: JointLoad = FREE_LIMB,
        external: tuple[float, float, float] = _NOT_EXTERNAL,
    ) -> tuple[Any, ...]:
        """The arguments of `sea_kernel.advance` for a write of dt from this state (what
        `step` / `step_external` pass it; bench/plant.py times the kernel with them)."""
        dwm, dwj = self._dw
        return (
            self._params,
            0.0 if current is None else current,
            current is not None,
            dt,
            self.substeps,
            self.iterations,
            *load,
            self.motor_angle,
            self.motor_velocity,
            self.joint_angle,
            self.joint_velocity,
            self.current,
            dwm,
            dwj,
            *external,
            self.winding_temperature,
            self.thermal_decay(dt),
            self.work_in_transit,
        )

    def thermal_decay(self, dt: float) -> float:
        """exp(-dt / tau_thermal) of the winding model, remembered for the last dt."""
        if dt != self._thermal_decay_dt:
            self._thermal_decay = math.exp(-dt / self._tau_th)
            self._thermal_decay_dt = dt
        return self._thermal_decay

    @property
    def kernel_params(self) -> Params:
        """The packed parameters `sea_kernel.advance` takes (sea_kernel.NAMES; read-only)."""
        return self._params

    def kernel_state(self) -> list[float]:
        """The state and last outputs in the order `sea_kernel.advance` returns them (what
        `take` reads back): a coupling that calls the kernel itself starts from this."""
        dwm, dwj = self._dw
        x, dx_dth, dx_dnut = self._partials(self.joint_angle, self.motor_angle)
        return [
            self.motor_angle,
            self.motor_velocity,
            self.joint_angle,
            self.joint_velocity,
            self.current,
            dwm,
            dwj,
            x,
            dx_dth,
            dx_dnut,
            self._partials_tau,
            self.last_motor_voltage,
            self.last_bus_current,
            self.last_mean_current,
            self.last_load_torque,
            self.last_device_torque,
            self.winding_temperature,
            self.work_in_transit,
            *self.last_energy,
        ]

    def _advance(
        self,
        current: float | None,
        dt: float,
        load: JointLoad,
        external: tuple[float, float, float],
    ) -> None:
        """Integrate over dt (sea_kernel.advance); with an external joint, to `external` =
        (joint angle, joint velocity, applied torque). Sets the state and the write's outputs."""
        self.take(sea_kernel.advance(*self.kernel_arguments(current, dt, load, external)))

    def take(self, out: Sequence[float]) -> None:
        """Set the state and the write's outputs from what `sea_kernel.advance` returned (a
        coupling that calls the kernel itself hands its result back here)."""
        (
            qm,
            self.motor_velocity,
            qj,
            self.joint_velocity,
            self.current,
            dwm,
            dwj,
            x,
            dx_dth,
            dx_dnut,
            self._partials_tau,
            self.last_motor_voltage,
            self.last_bus_current,
            self.last_mean_current,
            self.last_load_torque,
            self.last_device_torque,
            self.winding_temperature,
            self.work_in_transit,
        ) = out[:18]
        self.last_energy = EnergyTerms._make(out[18:])
        self.motor_angle = qm
        self.joint_angle = qj
        self._dw = (dwm, dwj)
        # the end state's partials, for the sensors and the device torque
        self._partials_qj = qj
        self._partials_qm = qm
        self._partials_val = (x, dx_dth, dx_dnut)
