"""DC motor and driver constants, with the provenance of every number.

The values come from `data/actuators.md` (copied into docs/device.md, section "Provenance"):
"verified" = FAULHABER datasheet, "secondary" = third-party source code that agrees with physics,
"derived" = computed by us from those with the ideal DC-motor equations, "assumed" = our choice
(stated with the bracket that justifies it). Nothing here is read from /work/shared at run time.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class MotorConstants:
    """One brushed DC motor (SI units)."""

    model: str
    torque_constant: float  # k_M [N m/A] (= back-EMF constant [V s/rad])
    resistance: float  # terminal resistance R [ohm]
    inductance: float  # rotor inductance L [H]
    rotor_inertia: float  # J [kg m^2]
    friction_torque: float  # Coulomb friction at the rotor [N m]
    viscous_friction: float  # [N m s/rad]
    continuous_current: float  # thermally continuous current [A]
    peak_current: float  # short-time current the driver allows [A]
    thermal_resistance: float  # winding to ambient, lumped one-node model [K/W]
    thermal_time_constant: float  # of the one-node model [s]
    max_winding_temperature: float  # [K]
    max_speed: float  # rotor speed limit [rad/s]
    provenance: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    @property
    def electrical_time_constant(self) -> float:
        """L/R [s]."""
        return self.inductance / self.resistance

    @property
    def mechanical_time_constant(self) -> float:
        """R J / k_M^2 [s] (datasheet tau_m)."""
        return self.resistance * self.rotor_inertia / self.torque_constant**2


@dataclass(frozen=True)
class DriverConstants:
    """H-bridge current driver on the battery bus; loss model P = 2 R_on i^2 + k_sw V |i| + P_q."""

    bus_voltage: float = 24.0  # battery nominal [V] (DESIGN.md assumption)
    pwm_frequency: float = 20_000.0  # [Hz]
    on_resistance: float = 0.05  # per MOSFET; two conduct at a time [ohm]
    switching_time: float = 50e-9  # rise+fall per PWM period: P_sw = f_pwm t_sw V |i| [s]
    quiescent_power: float = 0.1  # gate drive + logic while the bridge is enabled [W]
    max_duty: float = 0.95  # dead time: |V_winding| <= max_duty * V_bus [-]
    diode_drop: float = 0.7  # freewheel diode forward voltage (bridge off) [V]
    provenance: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    @property
    def max_voltage(self) -> float:
        """Largest mean winding voltage the bridge can apply [V]."""
        return self.max_duty * self.bus_voltage


_RPM = 2.0 * 3.141592653589793 / 60.0
_CELSIUS_0 = 273.15

ANKLE_MOTOR = MotorConstants(
    model="FAULHABER 3257 G 024 CR class (83 W)",
    torque_constant=37.7e-3,
    resistance=1.63,
    inductance=270e-6,
    rotor_inertia=50e-7,
    friction_torque=4.0e-3,
    viscous_friction=2.0e-6,
    continuous_current=1.94,
    peak_current=8.0,
    thermal_resistance=8.5,
    thermal_time_constant=50.0,
    max_winding_temperature=_CELSIUS_0 + 125.0,
    max_speed=7000.0 * _RPM,
    provenance={
        "model": "secondary: '83 W' matches the FAULHABER 3257 ... CR class (actuators.md 1)",
        "torque_constant": "secondary: 37.7 mNm/A, public simulation source (actuators.md 1)",
        "resistance": "secondary: 1.63 ohm, same source",
        "inductance": "secondary: 270 uH, same source",
        "rotor_inertia": "assumed: 50 g cm^2, inside the bracket 5.8 (2342) .. 120 (3863) g cm^2; "
        "gives tau_m = R J / k_M^2 = 5.7 ms, like the family's 4.8-6 ms. Datasheet value unknown",
        "friction_torque": "assumed: 4 mNm (verified 3863: 6.5 mNm, scaled to the smaller frame)",
        "viscous_friction": "assumed: 2e-6 N m s/rad (small; datasheets give none)",
        "continuous_current": "derived: 73 mNm rated torque (secondary) / k_M",
        "peak_current": "assumed: 8 A driver limit (stall current 24 V / 1.63 ohm = 14.7 A)",
        "thermal_resistance": "assumed: 8.5 K/W = R_th1 + R_th2 of the verified 3863 datasheet",
        "thermal_time_constant": "assumed: 50 s, winding constant of the verified 3863 datasheet",
        "max_winding_temperature": "assumed: 125 degC, usual graphite-commutated (CR) rating",
        "max_speed": "assumed: 7000 rpm (derived no-load speed at 24 V is 6080 rpm)",
    },
)

TOE_MOTOR = MotorConstants(
    model="FAULHABER 2342 S 024 CR class (30 W class)",
    torque_constant=26.1e-3,
    resistance=7.1,
    inductance=265e-6,
    rotor_inertia=5.8e-7,
    friction_torque=1.0e-3,
    viscous_friction=5.0e-7,
    continuous_current=0.7,
    peak_current=3.0,
    thermal_resistance=20.0,
    thermal_time_constant=20.0,
    max_winding_temperature=_CELSIUS_0 + 125.0,
    max_speed=9000.0 * _RPM,
    provenance={
        "model": "assumed: the paper's '30 W' toe motor; actuators.md's 2342 S 024 CR class",
        "torque_constant": "secondary: 26.1 mNm/A, two agreeing sources (actuators.md 1)",
        "resistance": "secondary: 7.1 ohm, two agreeing sources",
        "inductance": "secondary: 265 uH, two agreeing sources",
        "rotor_inertia": "secondary: 5.8 g cm^2 (MATLAB model); R J / k_M^2 = 6.0 ms = given tau_m",
        "friction_torque": "assumed: 1 mNm (no-load current ~0.04 A x k_M)",
        "viscous_friction": "assumed: 5e-7 N m s/rad",
        "continuous_current": "assumed: 0.7 A (3.5 W copper loss x 20 K/W = 70 K rise)",
        "peak_current": "assumed: 3 A driver limit (stall current 24 V / 7.1 ohm = 3.4 A)",
        "thermal_resistance": "assumed: 20 K/W lumped (small frame; no datasheet value here)",
        "thermal_time_constant": "assumed: 20 s lumped winding constant",
        "max_winding_temperature": "assumed: 125 degC, usual CR rating",
        "max_speed": "assumed: 9000 rpm (k_n 366 rpm/V x 24 V = 8780 rpm no-load, secondary)",
    },
)

DRIVER = DriverConstants(
    provenance={
        "bus_voltage": "assumed: 24 V nominal Li battery (DESIGN.md; the paper gives only 0.5 kg)",
        "pwm_frequency": "assumed: 20 kHz, usual inaudible PWM",
        "on_resistance": "assumed: 50 mOhm per MOSFET (small H-bridge class)",
        "switching_time": "assumed: 50 ns per period",
        "quiescent_power": "assumed: 0.1 W per enabled driver",
        "max_duty": "assumed: 95 % (dead time, bootstrap)",
        "diode_drop": "assumed: 0.7 V body diode",
    }
)
