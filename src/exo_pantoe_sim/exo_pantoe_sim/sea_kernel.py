"""The SEA's integration over one write, compiled (numba): the substep loop of `SeaPlant`.

This is the plant's one implementation of its physics (model and integrator: sea.py's module
docstring); `SeaPlant` validates its inputs, keeps its state as Python floats and calls
`advance` once per write. Compiled because the loop is the dynamic wearer's largest Python cost
(issue 14, "Determinism and speed"; docs/dependencies.md).

Floating point: numba without fastmath keeps IEEE semantics (no reassociation, no contraction
into fused multiply-adds), and math.cos / sin / exp are the C library's, as CPython's are, so a
write gives the same result on every run of the same machine and wheel. `x * x` is written where
CPython code would say `x ** 2` (which calls pow()).

Parameters come in one float64 array in the order of `NAMES` (flags as 0.0 / 1.0); `pack`
builds it. The compile cache (`cache=True`, in `__pycache__` beside this file; `make build`
fills it) is keyed on this file: every constant the kernel reads is defined here, so an edit
anywhere else cannot leave a stale compiled copy.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

# Stop damping ramps in over this penetration (a continuous force: see the joint and end stops)
END_STOP_DAMPING_DEPTH = 2.0e-4  # ball-screw end stops [m]
STOP_DAMPING_DEPTH = math.radians(0.5)  # joint range-of-motion stops [rad]

NAMES = (
    "k",  # spring stiffness [N/m]
    "tension_only",  # 1: the spring only pulls (the toe's Spring 2)
    "ratio",  # lead / 2 pi [m/rad]
    "kt",  # torque constant [N m/A]
    "R",  # winding resistance [ohm]
    "Lw",  # winding inductance [H]
    "J",  # rotor inertia [kg m^2]
    "fc",  # rotor Coulomb friction [N m]
    "b",  # rotor viscous friction [N m s/rad]
    "fwd_loss",  # 1 / forward screw efficiency - 1
    "back_loss",  # 1 - backward screw efficiency
    "vmax",  # driver's maximum winding voltage [V]
    "I",  # joint inertia [kg m^2] (1, unused, with an external joint)
    "locked",  # 1: rigid plate, the joint does not move
    "external",  # 1: MuJoCo integrates the joint
    "stop_lo",  # joint range-of-motion stops [rad]
    "stop_hi",
    "ks",  # stop stiffness [N m/rad]
    "bs",  # stop damping [N m s/rad]
    "g0",  # linkage: ankle La, theta_3, slider_home, rest, 0; toe r, beta0, D, rest, y_N
    "g1",
    "g2",
    "x_rest",
    "g4",
    "ankle",  # 1: the ankle's guide bar, 0: the toe lever
    "nut_lo",  # nut travel [m]
    "nut_hi",
    "k_nut_end",  # ball-screw end bumper stiffness at the nut [N/m]
    "k_end",  # the same as a rotor-side spring [N m/rad]
    "c_end",  # its damping [N m s/rad]
    "vbus",  # bus voltage [V]
    "vdiode",  # bus + two diode drops [V]
    "ron2",  # 2 x on-resistance [ohm]
    "ksw",  # f_pwm t_sw V_bus [W/A]
    "pq",  # quiescent power [W]
    "vd2",  # two diode drops [V]
    "ambient",  # ambient temperature [K]
    "rth",  # winding thermal resistance [K/W]
)
(
    K,
    TENSION_ONLY,
    RATIO,
    KT,
    R_W,
    L_W,
    J_R,
    FC,
    B_V,
    FWD_LOSS,
    BACK_LOSS,
    VMAX,
    I_J,
    LOCKED,
    EXTERNAL,
    STOP_LO,
    STOP_HI,
    KS,
    BS,
    G0,
    G1,
    G2,
    X_REST,
    G4,
    ANKLE,
    NUT_LO,
    NUT_HI,
    K_NUT_END,
    K_END,
    C_END,
    VBUS,
    VDIODE,
    RON2,
    KSW,
    PQ,
    VD2,
    AMBIENT,
    RTH,
) = range(len(NAMES))

Params = npt.NDArray[np.float64]


def pack(**values: float) -> Params:
    """The kernel's parameter array from every name in NAMES (flags as bools or 0/1)."""
    missing = [n for n in NAMES if n not in values]
    extra = sorted(set(values) - set(NAMES))
    if missing or extra:
        raise ValueError(f"sea_kernel.pack: missing {missing}, unknown {extra}")
    return np.array([float(values[n]) for n in NAMES], dtype=np.float64)


@njit(cache=True)
def partials(p: Params, qj: float, qm: float) -> tuple[float, float, float]:
    """(x, dx/dtheta, dx/dnut) at joint angle qj and motor angle qm: the same operations, in
    the same order, as the linkage's `partials(qj, ratio * qm)` (tests/sim/test_sea.py checks
    the two agree to the bit)."""
    g0 = p[G0]
    nut = p[RATIO] * qm
    if p[ANKLE] != 0.0:
        L = p[G2] + nut
        phi = qj + p[G1]
        c = math.cos(phi)
        Lc = math.sqrt(g0 * g0 + L * L - 2.0 * g0 * L * c)
        return Lc - p[X_REST], g0 * L * math.sin(phi) / Lc, (L - g0 * c) / Lc
    beta = p[G1] + qj
    cb = math.cos(beta)
    sb = math.sin(beta)
    a = p[G2] + nut
    dx = g0 * cb + a
    dy = g0 * sb - p[G4]
    ell = math.sqrt(dx * dx + dy * dy)
    return ell - p[X_REST], g0 * (-a * sb - p[G4] * cb) / ell, dx / ell


@njit(cache=True)
def deflection(p: Params, qj: float, nut: float) -> float:
    """The spring's exact deflection x [m] at joint angle qj and nut position nut: the value
    `partials` returns first, by the same operations in the same order (one copy of the
    linkage's geometry for every place the integrator needs only the value)."""
    g0 = p[G0]
    if p[ANKLE] != 0.0:
        L = p[G2] + nut
        c = math.cos(qj + p[G1])
        return math.sqrt(g0 * g0 + L * L - 2.0 * g0 * L * c) - p[X_REST]
    beta = p[G1] + qj
    dx = g0 * math.cos(beta) + (p[G2] + nut)
    dy = g0 * math.sin(beta) - p[G4]
    return math.sqrt(dx * dx + dy * dy) - p[X_REST]


@njit(cache=True)
def end_energy(p: Params, nut: float) -> float:
    """Energy in the ball-screw end stops at this nut position [J]."""
    if nut < p[NUT_LO]:
        d = p[NUT_LO] - nut
        return 0.5 * p[K_NUT_END] * (d * d)
    if nut > p[NUT_HI]:
        d = nut - p[NUT_HI]
        return 0.5 * p[K_NUT_END] * (d * d)
    return 0.0


@njit(cache=True)
def elastic_energy(p: Params, x: float, nut: float) -> float:
    """Spring (tension only: none when slack) plus end stops [J] at deflection x, nut."""
    e = 0.0 if (p[TENSION_ONLY] != 0.0 and x < 0.0) else 0.5 * p[K] * x * x
    return e + end_energy(p, nut)


# One explicit signature: compiled (or loaded from the cache) when this module is imported,
# never in a write (a realtime node's first tick must not pay it), and an int where a float
# is expected is converted instead of compiling a second version.
_ADVANCE = "UniTuple(float64, 29)(float64[::1], float64, boolean, float64, int64, int64, {})"
_ADVANCE = _ADVANCE.format(", ".join(["float64"] * 18))


# positional: a compiled function takes no keyword-only parameters
@njit(_ADVANCE, cache=True)
def advance(  # noqa: PLR0917
    p: Params,
    i_set: float,
    enabled: bool,
    dt: float,
    n: int,
    iters: int,
    Kl: float,
    Bl: float,
    th_ref: float,
    w_ref: float,
    tau_ff: float,
    qm: float,
    wm: float,
    qj: float,
    wj: float,
    i0: float,
    dwm: float,
    dwj: float,
    qj_end: float,
    wj_end: float,
    applied_torque: float,
    temperature: float,
    decay: float,
    transit0: float,
) -> tuple[float, ...]:
    """Integrate one write of dt in n substeps (`iters` force evaluations each).

    Inputs: the current set-point i_set (enabled False: open circuit), the joint load
    (Kl, Bl, th_ref, w_ref, tau_ff: sea.JointLoad), the state (rotor qm, wm; joint qj, wj;
    current i0; the last substep's velocity changes dwm, dwj, the next first guess), with an
    external joint its end angle and velocity (qj_end, wj_end) and the torque MuJoCo applied
    (all three unused otherwise), the winding temperature, exp(-dt / tau_thermal) and the work
    in transit (sea.py's module docstring).
    Returns (qm, wm, qj, wj, current, dwm, dwj; at the end, the linkage partials x, dx_dth,
    dx_dnut and the device torque; mean winding voltage, battery current, winding current,
    load torque and device torque; winding temperature; work in transit; then the write's
    EnergyTerms, in their order)."""
    k = p[K]
    tension_only = p[TENSION_ONLY] != 0.0
    ratio = p[RATIO]
    kt = p[KT]
    R = p[R_W]
    Lw = p[L_W]
    J = p[J_R]
    fc = p[FC]
    b = p[B_V]
    fwd_loss = p[FWD_LOSS]
    back_loss = p[BACK_LOSS]
    vmax = p[VMAX]
    I = p[I_J]
    locked = p[LOCKED] != 0.0
    external = p[EXTERNAL] != 0.0
    stop_lo = p[STOP_LO]
    stop_hi = p[STOP_HI]
    ks = p[KS]
    bs = p[BS]
    nut_lo = p[NUT_LO]
    nut_hi = p[NUT_HI]
    k_end = p[K_END]
    c_end = p[C_END]
    vdiode = p[VDIODE]
    ron2 = p[RON2]
    ksw = p[KSW]
    pq = p[PQ]
    vd2 = p[VD2]

    qj0 = qj
    wj0 = wj
    h = dt / n
    hh = 0.5 * h
    th_ref += hh * w_ref  # the reference moves on at its velocity over the write
    F = q_m = tau_dev = f_applied = cap = cap_screw = tau_static = damp = 0.0
    bm = b
    wm1 = wm
    wj1 = wj
    dth_ref = h * w_ref
    v_ext = 0.0
    if external:  # the joint on a straight line to its given end angle
        v_ext = (qj_end - qj) / dt
        wj = wj1 = v_ext
        dwj = 0.0
    i_prev = i0
    x0 = deflection(p, qj, ratio * qm)  # the spring's exact deflection at the start
    e_spring0 = elastic_energy(p, x0, ratio * qm)
    ke0 = 0.5 * J * wm * wm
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
            _, dx_dth, dx_dnut = partials(p, qj_h, qm_h)
            dx_dm = dx_dnut * ratio
            # Discrete gradient (Gonzalez): with x0, x1 the exact deflections at the ends
            # of the substep, F = (P(x1) - P(x0)) / (x1 - x0) and the gradient corrected
            # so that grad . dq = x1 - x0; then the spring's work on rotor and joint is
            # exactly its loss of energy, across the slack/taut kink too.
            x1 = deflection(p, qj + dqj, ratio * (qm + dqm))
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
                    q_end = -(end_energy(p, n1) - end_energy(p, n0)) / dn * ratio
                elif nut < nut_lo:
                    q_end = k_end * (nut_lo - nut) / ratio
                else:
                    q_end = k_end * (nut_hi - nut) / ratio
            # rotor: viscous friction at the mean velocity, implicit Coulomb (stiction)
            A = J + hh * bm
            B = J * wm + h * (kt * i + q_m + q_end - 0.5 * bm * wm)
            sgn = 1.0 if B > 0.0 else -1.0
            cap_screw = (back_loss if sgn * q_m > 0.0 else fwd_loss) * (q_m if q_m > 0.0 else -q_m)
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
        x0 = deflection(p, qj, ratio * qm)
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
        qj = qj_end
        wj = wj_end
    x_e, dxdth_e, dxdn_e = partials(p, qj, qm)
    f_e = 0.0 if (tension_only and x_e < 0.0) else k * x_e
    tau_e = -f_e * dxdth_e
    e_end = elastic_energy(p, x_e, ratio * qm)
    d_ind = 0.5 * Lw * (i_prev * i_prev - i0 * i0)
    battery = losses + copper + em + d_ind
    # one-node winding temperature, exact for constant copper loss over dt
    t_inf = p[AMBIENT] + p[RTH] * copper / dt
    if external:
        # the joint work MuJoCo's kick gave, and the half of this drift's spring work that the
        # next kick books (sea.py's module docstring)
        joint_work = applied_torque * 0.5 * dt * (wj0 + wj_end)
        transit = 0.5 * tau_e * (qj_end - qj0)
        d_transit = transit - transit0
        coupling = work - joint_work - d_transit
        tau_mean = applied_torque
    else:
        joint_work = work
        transit = transit0
        d_transit = coupling = 0.0
        tau_mean = tdev / n
    return (
        qm,
        wm,
        qj,
        wj,
        i_prev,
        dwm,
        dwj,
        x_e,
        dxdth_e,
        dxdn_e,
        tau_e,
        (vsum + Lw * (i_prev - i0)) / dt,
        battery / (p[VBUS] * dt),
        isum / dt,
        tload / n,
        tau_mean,
        t_inf + (temperature - t_inf) * decay,
        transit,
        battery,
        losses,
        copper,
        fric,
        screw,
        joint_work,
        e_end - e_spring0,
        0.5 * J * wm * wm - ke0,
        d_ind,
        coupling,
        d_transit,
    )


# ---- several external-joint plants, one MuJoCo substep (body/coupling.py) ---------------------
# `state` rows hold what `advance` returned last (its 29 values, in its order); `inputs` rows
# what a coupled write holds; `books` rows the running sums the coupling keeps.
N_STATE = 29
S_QM, S_WM, S_QJ, S_WJ, S_I, S_DWM, S_DWJ = range(7)
S_TAU, S_TEMPERATURE, S_TRANSIT = 10, 16, 17
S_BATTERY, S_JOINT_WORK, S_COUPLING = 18, 23, 27  # EnergyTerms.battery, .joint_work, .coupling
U_CURRENT, U_ENABLED, U_SUBSTEPS, U_ITERATIONS, U_DECAY = range(5)
N_INPUTS = 5
B_WORK, B_ABS_WORK, B_COUPLING, B_BATTERY = range(4)
N_BOOKS = 4

_F2 = "float64[:, ::1]"
_STEP_COUPLED = (
    f"void({_F2}, {_F2}, {_F2}, float64[::1], {_F2}, float64[::1], float64[::1], float64[::1], "
    "int64[::1], int64[::1], float64)"
)


@njit(_STEP_COUPLED, cache=True)
def step_coupled(  # noqa: PLR0917
    params: npt.NDArray[np.float64],
    state: npt.NDArray[np.float64],
    inputs: npt.NDArray[np.float64],
    torques: npt.NDArray[np.float64],
    books: npt.NDArray[np.float64],
    qpos: npt.NDArray[np.float64],
    qvel: npt.NDArray[np.float64],
    qfrc_applied: npt.NDArray[np.float64],
    qadr: npt.NDArray[np.int64],
    dadr: npt.NDArray[np.int64],
    h: float,
) -> None:
    """Advance plant k (row k of params, state, inputs, books) over a substep h in which its
    joint went to (qpos[qadr[k]], qvel[dadr[k]]) under the torque in qfrc_applied[dadr[k]]
    (kept as torques[k]): `advance` with no joint load, as `SeaPlant.step_external`; book the
    device work, its absolute value, the coupling term and the battery energy
    (body/coupling.py's DeviceBooks, in that order); and put the spring's torque at the end
    state into qfrc_applied[dadr[k]], the next substep's kick."""
    for k in range(state.shape[0]):
        s = state[k]
        u = inputs[k]
        d = dadr[k]
        torques[k] = qfrc_applied[d]
        out = advance(
            params[k],
            u[U_CURRENT],
            u[U_ENABLED] != 0.0,
            h,
            int(u[U_SUBSTEPS]),
            int(u[U_ITERATIONS]),
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            s[S_QM],
            s[S_WM],
            s[S_QJ],
            s[S_WJ],
            s[S_I],
            s[S_DWM],
            s[S_DWJ],
            qpos[qadr[k]],
            qvel[d],
            torques[k],
            s[S_TEMPERATURE],
            u[U_DECAY],
            s[S_TRANSIT],
        )
        for i in range(N_STATE):
            s[i] = out[i]
        w = out[S_JOINT_WORK]
        b = books[k]
        b[B_WORK] += w
        b[B_ABS_WORK] += w if w > 0.0 else -w
        b[B_COUPLING] += out[S_COUPLING]
        b[B_BATTERY] += out[S_BATTERY]
        qfrc_applied[d] = out[S_TAU]
