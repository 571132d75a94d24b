"""Joint linkages: spring length as a function of joint angle and nut position, and inverses.

Both linkages are described by one function, the spring deflection x = X(theta, s), where theta
is the joint angle and s the nut position along its ball screw (both in DESIGN.md's signs: + nut
extends the spring when the joint is held). Everything the HAL and the plant need follows:
  * joint torque per spring force (virtual work): a spring force F (+ = tension) does work
    -F dX on the linkage, so tau_joint = -F dX/dtheta, moment_arm = -dX/dtheta;
  * force on the nut: -F dX/ds (the screw sees this).
The hot path (`partials`, `joint_angle`) is plain floats and the math module: it runs every 1 ms
tick in the HAL and several times per tick in the plant.

Ankle (paper Eqs. 15-17, a rotating guide-bar mechanism): triangle A (ankle hinge), B (slider on
the shank, |AB| = L set by Motor 1 through the ball screw), C (hinge on the foot, |AC| = La).
Bar c = BC has length Lc = rest length + spring deflection (Spring 1 sits in bar c). In the
shank frame (x forward, y up, shank along +y) B = (0, L); with the foot at the neutral pose
C = (L3, -H1): La = sqrt(L3^2 + H1^2) (Eq. 17) and the angle BAC is pi - atan(L3/H1) = theta_3
(Eq. 16; the paper's text names H2, Table I and this construction give H1). Plantarflexion by
theta rotates the foot clockwise (toe down), which opens BAC to theta_3 + theta, so
Eq. 15 theta_1 = arccos((La^2 + L^2 - Lc^2) / (2 La L)) - theta_3 holds verbatim with
theta_1 + = plantarflexion as in Table I. (With C at the heel, (-L3, -H1), Eq. 15 would give
+ = dorsiflexion, contradicting the -16..+27 deg range: docs/device.md.) Consequence: spring
tension closes the triangle, i.e. drives dorsiflexion: the ankle moment arm is negative.

Toe: the toe carries a lever of length r at the toe joint T; its tip P is at angle
beta = beta0 + theta (counter-clockwise from the foot's forward axis, theta + = dorsiflexion).
Spring 2 runs from P backwards to an anchor on the toe ball-screw nut, N = (-(D + s), y_N).
Dorsiflexion swings P forward, away from N, and extends Spring 2 (tension only): moment arm < 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

_NAN = float("nan")


@dataclass(frozen=True)
class AnkleGuideBar:
    """Geometry of the ankle guide-bar linkage [m]; angles in rad."""

    heel_distance: float = 0.068  # L3, Table I (level distance ankle - heel end)
    ankle_height: float = 0.083  # H1, Table I
    slider_home: float = 0.200  # L = |AB| at nut position 0 (assumed)
    bar_rest_length: float | None = None  # Lc at zero deflection; None: = Lc(theta=0, s=0)
    # derived (filled in __post_init__)
    La: float = field(init=False, repr=False)
    theta_3: float = field(init=False, repr=False)
    rest: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        La = math.hypot(self.heel_distance, self.ankle_height)
        theta_3 = math.pi - math.atan(self.heel_distance / self.ankle_height)
        object.__setattr__(self, "La", La)
        object.__setattr__(self, "theta_3", theta_3)
        if self.bar_rest_length is None:
            L = self.slider_home
            rest = math.sqrt(La * La + L * L - 2.0 * La * L * math.cos(theta_3))
        else:
            rest = self.bar_rest_length
        object.__setattr__(self, "rest", rest)

    def slider(self, nut: float) -> float:
        """L = |AB| for a nut position [m]."""
        return self.slider_home + nut

    def bar_length(self, theta: float, nut: float) -> float:
        """Lc for joint angle theta and nut position (law of cosines)."""
        L = self.slider_home + nut
        La = self.La
        return math.sqrt(La * La + L * L - 2.0 * La * L * math.cos(theta + self.theta_3))

    def partials(self, theta: float, nut: float) -> tuple[float, float, float]:
        """(x, dx/dtheta, dx/dnut): spring deflection and its partial derivatives."""
        L = self.slider_home + nut
        La = self.La
        phi = theta + self.theta_3
        c = math.cos(phi)
        Lc = math.sqrt(La * La + L * L - 2.0 * La * L * c)
        return Lc - self.rest, La * L * math.sin(phi) / Lc, (L - La * c) / Lc

    def joint_angle(self, nut: float, deflection: float) -> float:
        """Eq. 15: theta_1 from the slider and bar lengths; NaN if no triangle closes."""
        L = self.slider_home + nut
        Lc = self.rest + deflection
        La = self.La
        c = (La * La + L * L - Lc * Lc) / (2.0 * La * L)
        if not -1.0 <= c <= 1.0:
            return _NAN
        return math.acos(c) - self.theta_3


@dataclass(frozen=True)
class ToeLever:
    """Geometry of the toe lever and Spring 2 [m]; angles in rad."""

    lever_length: float = 0.020  # r (assumed)
    lever_angle_at_zero: float = -0.75 * math.pi  # beta0: lever points back-down at toe 0 (assumed)
    anchor_distance: float = 0.080  # D: nut anchor behind the toe joint at nut 0 (assumed)
    anchor_height: float = -0.020  # y_N: anchor level = lever tip level at 45 deg (assumed)
    spring_rest_length: float | None = None  # free length; None: = |PN| at theta=0, s=0
    rest: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.spring_rest_length is None:
            rest = self._length(0.0, 0.0)
        else:
            rest = self.spring_rest_length
        object.__setattr__(self, "rest", rest)

    def _length(self, theta: float, nut: float) -> float:
        beta = self.lever_angle_at_zero + theta
        r = self.lever_length
        dx = r * math.cos(beta) + self.anchor_distance + nut
        dy = r * math.sin(beta) - self.anchor_height
        return math.hypot(dx, dy)

    def spring_length(self, theta: float, nut: float) -> float:
        """|PN|: distance between the lever tip and the nut anchor."""
        return self._length(theta, nut)

    def partials(self, theta: float, nut: float) -> tuple[float, float, float]:
        """(x, dx/dtheta, dx/dnut); x < 0 means Spring 2 is slack."""
        beta = self.lever_angle_at_zero + theta
        r = self.lever_length
        cb = math.cos(beta)
        sb = math.sin(beta)
        a = self.anchor_distance + nut
        dx = r * cb + a
        dy = r * sb - self.anchor_height
        ell = math.sqrt(dx * dx + dy * dy)
        return ell - self.rest, r * (-a * sb - self.anchor_height * cb) / ell, dx / ell

    def joint_angle(self, nut: float, deflection: float) -> float:
        """Toe angle from the spring length and nut position; NaN if no pose fits."""
        r = self.lever_length
        a = self.anchor_distance + nut
        yn = self.anchor_height
        ell = self.rest + deflection
        R = math.sqrt(a * a + yn * yn)
        c = (ell * ell - r * r - a * a - yn * yn) / (2.0 * r * R)
        if not -1.0 <= c <= 1.0:
            return _NAN
        # a cos(beta) - y_N sin(beta) = R cos(beta + psi); branch beta + psi in (-pi, 0)
        beta = -math.acos(c) - math.atan2(yn, a)
        return beta - self.lever_angle_at_zero
