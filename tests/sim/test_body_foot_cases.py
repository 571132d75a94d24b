"""The exo foot's three mechanisms in the MuJoCo body (issue 14): rigid plate, passive toe,
active toe."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body import reference
from exo_pantoe_sim.body.errors import BodyParameterError
from exo_pantoe_sim.body.mjcf import FOOT_CASES, WEARER_JOINTS, generate, sensor_names
from exo_pantoe_sim.body.sim import BodySim, compile_model, walk

mujoco = pytest.importorskip("mujoco")
P = body_params.load()
TOE = WEARER_JOINTS.index("toe_r")


def _id(m: object, kind: object, name: str) -> int:
    return int(mujoco.mj_name2id(m, kind, name))


def test_rigid_plate_welds_the_toe_by_the_tree_one_dof_fewer_and_no_equality() -> None:
    active, rigid = compile_model(P, "active_toe"), compile_model(P, "rigid_plate")
    assert rigid.nv == active.nv - 1 and rigid.nu == active.nu - 1
    assert rigid.neq == 0  # not a (soft, working) equality constraint
    j = mujoco.mjtObj.mjOBJ_JOINT
    b = mujoco.mjtObj.mjOBJ_BODY
    assert _id(rigid, j, "toe_r") == -1 and _id(rigid, j, "toe_l") >= 0
    toe, rear = _id(rigid, b, "toe_r"), _id(rigid, b, "rearfoot_r")
    assert rigid.body_parentid[toe] == rear and rigid.body_weldid[toe] == rigid.body_weldid[rear]
    assert (
        _id(active, b, "toe_r") >= 0
        and active.body_weldid[_id(active, b, "toe_r")]
        != (active.body_weldid[_id(active, b, "rearfoot_r")])
    )
    # the toe keeps its mass, contact spheres and sensor sites
    assert mujoco.mj_getTotalmass(rigid) == pytest.approx(mujoco.mj_getTotalmass(active))
    assert rigid.ngeom == active.ngeom and rigid.nsite == active.nsite
    assert rigid.nsensordata == len(sensor_names("rigid_plate")) == active.nsensordata - 1
    assert "tau_toe_r" not in sensor_names("rigid_plate")
    # passive and active toe are the same mechanism (the SEA's current differs, not the body)
    assert generate(P, "passive_toe").replace("passive_toe", "X") == generate(
        P, "active_toe"
    ).replace("active_toe", "X")


def test_an_unknown_foot_case_is_refused_naming_the_field_and_the_cases() -> None:
    with pytest.raises(BodyParameterError, match="foot_case: 'flexible' is not one of rigid_plate"):
        generate(P, "flexible")
    with pytest.raises(BodyParameterError, match="foot_case"):
        BodySim(P, reference.load(1.1), foot_case="toe")


@pytest.mark.parametrize("case", FOOT_CASES)
def test_cli_exports_each_foot_case(tmp_path: Path, case: str) -> None:
    out = tmp_path / f"{case}.xml"
    argv = [sys.executable, "-m", "exo_pantoe_sim.body.cli", "model", "--out", str(out)]
    r = subprocess.run(
        [*argv, "--foot-case", case], capture_output=True, text=True, timeout=120, check=False
    )
    assert r.returncode == 0, r.stderr
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nv == (10 if case == "rigid_plate" else 11)
    assert f"({case})" in r.stdout


def test_the_rigid_plate_walks_three_strides_and_its_toe_contacts_still_sense() -> None:
    g = reference.load(1.1)
    # the shipped gait was found with a toe joint: with the rigid plate (no device) the
    # optimised gait walks with every run check on until the guide's x/z force passes 0.5 BW
    # at 8.031 s (measured, docs/wearer.md; the learning search's gait: at 1.144 s)
    ended = walk(BodySim(P, g, foot_case="rigid_plate"), 9 * g.n, raise_on_end=False).ended
    assert ended is not None and ended.cause == "guide_force" and 7.5 < ended.time < 8.5
    sim = BodySim(P, g, foot_case="rigid_plate")
    tr = walk(sim, 3 * g.n)
    assert len(tr.t) == 3 * g.n
    assert np.all(tr.q[:, TOE] == 0.0) and np.all(tr.tau[:, TOE] == 0.0)  # welded: 0 column
    heel, forefoot, toe = tr.regions[:, 0], tr.regions[:, 1], tr.regions[:, 2]
    assert toe.max() > 50.0  # the welded toe's spheres carry load at push-off
    assert heel.max() > 200.0 and forefoot.max() > 200.0
    # the toe region loads after the heel within the stride, as it rolls over the plate
    first = slice(0, g.n)
    assert np.argmax(toe[first] > 20.0) > np.argmax(heel[first] > 20.0)
    # the toe's load reaches the sole sum of the toe body (its own site) and so the GRF
    assert np.all(tr.grf[:, 0] >= tr.regions[:, :3].sum(axis=1) - 1e-6)


def test_active_and_rigid_walks_differ_only_by_the_toe_joint() -> None:
    g = reference.load(1.1)
    a = walk(BodySim(P, g, foot_case="active_toe"), 200)
    p = walk(BodySim(P, g, foot_case="passive_toe"), 200)
    r = walk(BodySim(P, g, foot_case="rigid_plate", guide_limit=False), 200)
    assert np.array_equal(a.q, p.q)  # same mechanism, no device current here
    assert np.any(a.q[:, TOE] != 0.0) and np.all(r.q[:, TOE] == 0.0)
    assert not np.array_equal(a.q[:, :TOE], r.q[:, :TOE])  # the welded toe changes the walk
