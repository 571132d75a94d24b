"""MJCF of the 9-segment planar body, generated from validated BodyParams.

Segments: head-arms-trunk with pelvis (the root: slides x, z and pitch about y), and per leg
thigh, shank, rearfoot, toe. The right leg is the exo leg (Table I joint ranges, device and
battery masses as bodies of their own on its shank and foot); the left has the same foot
geometry with a passive-range MTP joint. Every hinge turns about y; the axis signs give the
stack's conventions: hip and knee flexion +, ankle plantarflexion +, toe dorsiflexion +, trunk
pitch + = forward lean (docs/conventions.md).

Contact: spheres along the whole sole (heel end to toe tip, <= contact_spacing apart) are the
only colliding geoms. Sensing is separate: per foot three touch-sensor site volumes (heel,
forefoot, toe) sum the normal force of the contacts inside them, and two "sole" sites (rearfoot
and toe) sum all of the foot's contacts for the ground-truth vertical GRF. MuJoCo `contact`
sensors (reduce="netforce") give each foot's ground force with its friction and moment in
world axes: the heel and forefoot regions (their sites), the rearfoot and the toe (their
bodies); body/foot_forces.py turns them into region forces and the centre of pressure.

Actuation: one MuJoCo `general` actuator per wearer joint and per guide axis with an affine
bias, force = ctrl - stiffness q - damping qdot, so that the damping is integrated implicitly
(`implicitfast`); ctrl carries feedforward + stiffness q_ref + damping qdot_ref.
The wearer's torque is clipped to max torque by the actuator's force range (the exo ankle's to
strength x max torque: WEAK_JOINT).

Foot cases (issue 14; `generate(p, foot_case)`): `active_toe` and `passive_toe` keep the exo
toe hinge (they differ only in the toe SEA's current, which the device coupling sets);
`rigid_plate` welds the exo toe to the rearfoot by the kinematic tree itself: the toe body
stays (mass, geoms, contact spheres and sensor sites, at the neutral 0 deg) but has no joint,
so the model has one DOF fewer and no wearer toe actuator. An equality constraint instead
would be soft and do work. MuJoCo's energy flag is on (data.energy, for body/energy.py).
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from exo_pantoe_sim.body.errors import BodyParameterError
from exo_pantoe_sim.body.params import BodyParams

LEGS = ("r", "l")  # r = exo leg
JOINTS = ("hip", "knee", "ankle", "toe")
WEARER_JOINTS = tuple(f"{j}_{leg}" for leg in LEGS for j in JOINTS)
# The paper's subject: his "right ankle is injured and can not output sufficient power" (Sec. IV).
# `strength` is that ankle's torque capacity (its clip) as a fraction of a healthy one's; his
# control (feedforward and impedance about the reference) stays a healthy walker's, so a weak
# ankle saturates where the gait asks for more than it has. Every other joint keeps its capacity.
WEAK_JOINT = "ankle_r"
GUIDE_AXES = ("x", "z", "pitch")
ROOT_JOINTS = ("root_x", "root_z", "root_pitch")
REGIONS = ("heel", "forefoot", "toe")
# MuJoCo contact sensors per leg: name -> (matching attributes, data). A contact sensor reports
# the force of its first matched object on its second: a site-matched region's is the foot's
# on the world (a site cannot be the second object), a body's is the world's on the foot.
_CONTACT_DATA = {
    "force": ("fx", "fy", "fz"),
    "torque": ("tx", "ty", "tz"),
    "pos": ("px", "py", "pz"),
}
CONTACT_SENSORS = {
    "heel": ('site="heel_{leg}" body2="world"', ("force",)),
    "forefoot": ('site="forefoot_{leg}" body2="world"', ("force",)),
    "rear": ('body1="world" body2="rearfoot_{leg}"', ("force", "torque", "pos")),
    "toe": ('body1="world" body2="toe_{leg}"', ("force", "torque", "pos")),
}


def _components(sensor: str) -> list[str]:
    """Contact sensor `sensor`'s values in sensordata order (e.g. fx fy fz tx ty tz px py pz)."""
    return [c for d in CONTACT_SENSORS[sensor][1] for c in _CONTACT_DATA[d]]


def contact_component(sensor: str, component: str) -> int:
    """Offset of `component` (e.g. "fz", "ty", "px") within contact sensor `sensor`'s values."""
    return _components(sensor).index(component)


# sensordata layout (sensor order below), one name per value: per leg the three regions then
# the two sole sums, the actuator forces of the wearer joints and of the guide, then per leg
# the contact sensors' components (`grf_<sensor>_<leg>_<component>`).
SENSOR_NAMES = (
    *(f"{reg}_{leg}" for leg in LEGS for reg in (*REGIONS, "sole_rear", "sole_toe")),
    *(f"tau_{j}" for j in WEARER_JOINTS),
    *(f"guide_{a}" for a in GUIDE_AXES),
    *(f"grf_{s}_{leg}_{c}" for leg in LEGS for s in CONTACT_SENSORS for c in _components(s)),
)
FOOT_CASES = ("rigid_plate", "passive_toe", "active_toe")
DEFAULT_FOOT_CASE = "active_toe"
EXO_TOE = "toe_r"


def check_foot_case(foot_case: str) -> str:
    """`foot_case` itself, or BodyParameterError naming the field and the allowed values."""
    if foot_case not in FOOT_CASES:
        raise BodyParameterError(f"foot_case: {foot_case!r} is not one of {', '.join(FOOT_CASES)}")
    return foot_case


def model_joints(foot_case: str = DEFAULT_FOOT_CASE) -> tuple[str, ...]:
    """The wearer joints the model of `foot_case` has (WEARER_JOINTS order, actuator order)."""
    check_foot_case(foot_case)
    if foot_case == "rigid_plate":
        return tuple(j for j in WEARER_JOINTS if j != EXO_TOE)
    return WEARER_JOINTS


def sensor_names(foot_case: str = DEFAULT_FOOT_CASE) -> tuple[str, ...]:
    """sensordata layout of `foot_case`'s model (SENSOR_NAMES less a welded toe's torque)."""
    joints = model_joints(foot_case)
    return tuple(n for n in SENSOR_NAMES if not n.startswith("tau_") or n[4:] in joints)


# hinge axes (y components) giving the positive senses above
AXIS_Y = {"hip": -1, "knee": 1, "ankle": 1, "toe": -1, "root_pitch": 1}
LEG_Y = {"r": -0.09, "l": 0.09}  # lateral offset, for the viewer only (planar dynamics)


def _v(*xs: float) -> str:
    return " ".join(f"{x:.6g}" for x in xs)


def standing_pelvis_height(p: BodyParams) -> float:
    """Hip-joint height above the ground when standing straight [m]."""
    return p.segment_length("thigh") + p.segment_length("shank") + p["ankle_height"]


def _inertial(mass: float, pos: tuple[float, float, float], iyy: float) -> str:
    # planar: only Iyy acts; Ixx, Izz set equal so the tensor is valid
    return f'<inertial pos="{_v(*pos)}" mass="{mass:.6g}" diaginertia="{_v(iyy, iyy, iyy)}"/>'


def _joint(name: str, kind: str, lo: float, hi: float, armature: float) -> str:
    ay = AXIS_Y[kind]
    return (
        f'<joint name="{name}" type="hinge" axis="0 {ay} 0" limited="true" '
        f'range="{lo:.6g} {hi:.6g}" armature="{armature:.6g}"/>'
    )


def _leg(p: BodyParams, leg: str, foot_case: str) -> str:
    exo = leg == "r"
    toe_joint = not (exo and foot_case == "rigid_plate")
    y = LEG_Y[leg]
    r = p["contact_radius"]
    lt, ls = p.segment_length("thigh"), p.segment_length("shank")
    ah, ax = p["ankle_height"], p["ankle_from_heel"]
    tj = p.toe_joint_from_heel
    arm = p["armature"]
    ankle_range = (
        ("exo_ankle_min_deg", "exo_ankle_max_deg") if exo else ("ankle_min_deg", "ankle_max_deg")
    )
    toe_range = ("exo_toe_min_deg", "exo_toe_max_deg") if exo else ("toe_min_deg", "toe_max_deg")
    sole_z = -ah + r  # sphere centres: bottoms touch the sole plane
    # foot COM: midpoint of Winter's malleolus -> MT head line (ankle -> toe joint)
    cf = p["foot_com_fraction"]
    foot_com = ((tj - ax) * cf, 0.0, -ah * cf)
    toe_com = (p["toe_length"] / 2.0, 0.0, 0.0)
    out = [
        f'<body name="thigh_{leg}" pos="0 {y} 0">',
        _joint(f"hip_{leg}", "hip", p["hip_min_deg"], p["hip_max_deg"], arm),
        _inertial(
            p.segment_mass("thigh"),
            (0, 0, -p["thigh_com_fraction"] * lt),
            p.segment_inertia("thigh"),
        ),
        f'<geom type="capsule" fromto="0 0 0 0 0 {-lt:.6g}" size="0.05" rgba="0.7 0.6 0.5 1"/>',
        f'<body name="shank_{leg}" pos="0 0 {-lt:.6g}">',
        _joint(f"knee_{leg}", "knee", p["knee_min_deg"], p["knee_max_deg"], arm),
        _inertial(
            p.segment_mass("shank"),
            (0, 0, -p["shank_com_fraction"] * ls),
            p.segment_inertia("shank"),
        ),
        f'<geom type="capsule" fromto="0 0 0 0 0 {-ls:.6g}" size="0.04" rgba="0.7 0.6 0.5 1"/>',
    ]
    if exo:
        md = p["device_mass"] * p["device_shank_share"]
        out += [
            f'<body name="device_shank_{leg}" pos="{p["device_shank_forward"]:.6g} 0 '
            f'{-p["device_shank_com_from_knee"] * ls:.6g}">',
            _inertial(max(md, 1e-6), (0, 0, 0), max(md, 1e-6) * 0.03**2),
            '<geom type="box" size="0.03 0.03 0.06" rgba="0.2 0.3 0.8 1"/>',
            "</body>",
            f'<body name="battery_{leg}" pos="{p["device_shank_forward"]:.6g} 0 '
            f'{-p["battery_com_from_knee"] * ls:.6g}">',
            _inertial(
                max(p["battery_mass"], 1e-6), (0, 0, 0), max(p["battery_mass"], 1e-6) * 0.03**2
            ),
            '<geom type="box" size="0.025 0.04 0.05" rgba="0.1 0.1 0.1 1"/>',
            "</body>",
        ]
    out += [
        f'<body name="rearfoot_{leg}" pos="0 0 {-ls:.6g}">',
        _joint(f"ankle_{leg}", "ankle", p[ankle_range[0]], p[ankle_range[1]], arm),
        _inertial(p.segment_mass("rearfoot"), foot_com, p.segment_inertia("rearfoot")),
        f'<geom type="box" pos="{(tj / 2 - ax):.6g} 0 {-ah / 2:.6g}" '
        f'size="{tj / 2:.6g} 0.04 {ah / 2 - r:.6g}" rgba="0.5 0.5 0.5 0.6"/>',
    ]
    if exo:
        mf = p["device_mass"] * (1.0 - p["device_shank_share"])
        out += [
            f'<body name="device_foot_{leg}" pos="{p["device_foot_com_from_heel"] - ax:.6g} 0 '
            f'{-ah + p["device_foot_height"]:.6g}">',
            _inertial(max(mf, 1e-6), (0, 0, 0), max(mf, 1e-6) * 0.05**2),
            '<geom type="box" size="0.05 0.045 0.01" rgba="0.2 0.3 0.8 1"/>',
            "</body>",
        ]
    for i, s in enumerate(p.contact_points("rearfoot")):
        out.append(
            f'<geom name="c_rear_{leg}{i}" class="contact" pos="{s - ax:.6g} 0 {sole_z:.6g}"/>'
        )
    out += _sites(p, leg, "rearfoot", -ax, sole_z)
    out += [
        f'<body name="toe_{leg}" pos="{tj - ax:.6g} 0 {sole_z:.6g}">',
        *(
            [_joint(f"toe_{leg}", "toe", p[toe_range[0]], p[toe_range[1]], arm)]
            if toe_joint
            else []
        ),
        _inertial(p.segment_mass("toe"), toe_com, p.segment_inertia("toe")),
        f'<geom type="capsule" fromto="0 0 0 {p["toe_length"]:.6g} 0 0" size="{r:.6g}" '
        'contype="0" conaffinity="0" rgba="0.5 0.5 0.5 0.6"/>',
    ]
    for i, s in enumerate(p.contact_points("toe")):
        out.append(f'<geom name="c_toe_{leg}{i}" class="contact" pos="{s - tj:.6g} 0 0"/>')
    out += _sites(p, leg, "toe", -tj, 0.0)
    out += ["</body>", "</body>", "</body>", "</body>"]
    return "\n".join(out)


def _box_site(name: str, x0: float, x1: float, z: float, half_z: float) -> str:
    return (
        f'<site name="{name}" type="box" pos="{(x0 + x1) / 2:.6g} 0 {z:.6g}" '
        f'size="{(x1 - x0) / 2:.6g} 0.06 {half_z:.6g}" rgba="1 0.5 0 0.2"/>'
    )


def _sites(p: BodyParams, leg: str, part: str, heel_x: float, sole_z: float) -> list[str]:
    """Sensor sites in a foot body's frame; heel_x = frame x of the heel end."""
    margin = p["contact_radius"] + 0.01  # covers contact points, which sit within r of a centre
    tj = p.toe_joint_from_heel
    end = p["foot_length"] + margin
    if part == "rearfoot":
        return [
            _box_site(
                f"heel_{leg}", heel_x - margin, heel_x + p["heel_region_end"], sole_z, margin
            ),
            _box_site(
                f"forefoot_{leg}",
                heel_x + p["forefoot_region_start"],
                heel_x + tj + margin,
                sole_z,
                margin,
            ),
            _box_site(f"sole_rear_{leg}", heel_x - margin, heel_x + tj + margin, sole_z, margin),
        ]
    return [
        _box_site(f"toe_{leg}", heel_x + tj, heel_x + end, sole_z, margin),
        _box_site(f"sole_toe_{leg}", heel_x + tj, heel_x + end, sole_z, margin),
    ]


def strength_of(p: BodyParams, joint: str) -> float:
    """The wearer's muscle capacity at `joint` as a fraction of a healthy adult's [-]."""
    return float(p["strength"]) if joint == WEAK_JOINT else 1.0


def _actuator(name: str, joint: str, stiffness: float, damping: float, limit: float | None) -> str:
    force = f' forcelimited="true" forcerange="{-limit:.6g} {limit:.6g}"' if limit else ""
    return (
        f'<general name="{name}" joint="{joint}" gainprm="1" biastype="affine" '
        f'biasprm="0 {-stiffness:.6g} {-damping:.6g}" ctrllimited="false"{force}/>'
    )


def generate(p: BodyParams, foot_case: str = DEFAULT_FOOT_CASE) -> str:
    """The MJCF text of the body described by `p`, with the exo foot of `foot_case`."""
    joints = model_joints(foot_case)
    lh = p.segment_length("hat")
    tick = p["tick"] / p["substeps"]
    tc = max(p["contact_timeconst"], 2.0 * tick)  # MuJoCo's stability floor, stated not hidden
    hip_z = standing_pelvis_height(p) + 0.01
    hat = p.segment_mass("hat")
    acts = [
        _actuator(
            f"act_{j}_{leg}",
            f"{j}_{leg}",
            p[f"{j}_stiffness"],
            p[f"{j}_damping"],
            strength_of(p, f"{j}_{leg}") * p[f"{j}_max_torque"],
        )
        for leg in LEGS
        for j in JOINTS
        if f"{j}_{leg}" in joints
    ]
    acts += [
        _actuator(f"guide_{a}", jn, p[f"guide_{a}_stiffness"], p[f"guide_{a}_damping"], None)
        for a, jn in zip(GUIDE_AXES, ROOT_JOINTS, strict=True)
    ]
    sensors = []
    for leg in LEGS:
        for reg in (*REGIONS, "sole_rear", "sole_toe"):
            sensors.append(f'<touch name="{reg}_{leg}" site="{reg}_{leg}"/>')
    for j in joints:
        sensors.append(f'<actuatorfrc name="tau_{j}" actuator="act_{j}"/>')
    for a in GUIDE_AXES:
        sensors.append(f'<actuatorfrc name="guide_{a}" actuator="guide_{a}"/>')
    for leg in LEGS:
        for name, (match, data) in CONTACT_SENSORS.items():
            sensors.append(
                f'<contact name="grf_{name}_{leg}" {match.format(leg=leg)} '
                f'data="{" ".join(data)}" reduce="netforce"/>'
            )
    title = quoteattr(f"exo_pantoe body {p['body_mass']:g} kg {p['height']:g} m, {foot_case}")
    return "\n".join(
        [
            f"<mujoco model={title}>",
            '<compiler angle="degree" inertiafromgeom="false" autolimits="true"/>',
            f'<option timestep="{tick:.6g}" gravity="0 0 {-p["gravity"]:.6g}" '
            'integrator="implicitfast">',
            '<flag energy="enable"/>',
            "</option>",
            # userdata[0]: the right leg's share of the vertical GRF seen by the last tick (the
            # trunk balance's memory, kept in MuJoCo's state so mj_setState restores it)
            '<size nuserdata="1"/>',
            "<default>",
            '<geom contype="0" conaffinity="0" density="0"/>',
            '<default class="contact">',
            f'<geom type="sphere" size="{p["contact_radius"]:.6g}" contype="1" conaffinity="0" '
            f'condim="3" friction="{p["friction"]:.6g} 0.005 0.0001" '
            f'solref="{tc:.6g} {p["contact_dampratio"]:.6g}" rgba="0.9 0.2 0.2 1"/>',
            "</default>",
            "</default>",
            "<worldbody>",
            '<light pos="0 0 3" dir="0 0 -1"/>',
            '<geom name="floor" type="plane" size="50 2 0.1" contype="0" conaffinity="1" '
            'rgba="0.8 0.85 0.8 1"/>',
            f'<body name="hat" pos="0 0 {hip_z:.6g}">',
            '<joint name="root_x" type="slide" axis="1 0 0"/>',
            f'<joint name="root_z" type="slide" axis="0 0 1" ref="{hip_z:.6g}"/>',
            f'<joint name="root_pitch" type="hinge" axis="0 {AXIS_Y["root_pitch"]} 0"/>',
            _inertial(hat, (0, 0, p["hat_com_fraction"] * lh), p.segment_inertia("hat")),
            f'<geom type="capsule" fromto="0 0 0 0 0 {lh:.6g}" size="0.12" rgba="0.6 0.7 0.8 1"/>',
            f'<geom type="sphere" pos="0 0 {lh + 0.12:.6g}" size="0.1" rgba="0.6 0.7 0.8 1"/>',
            _leg(p, "r", foot_case),
            _leg(p, "l", foot_case),
            "</body>",
            "</worldbody>",
            "<actuator>",
            *acts,
            "</actuator>",
            "<sensor>",
            *sensors,
            "</sensor>",
            "</mujoco>",
        ]
    )
