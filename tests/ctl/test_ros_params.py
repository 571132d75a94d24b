"""`param list|get|set|describe|dump` against an in-test lifecycle node."""

from __future__ import annotations

import pytest
import yaml

from .conftest import Ctl
from .fake_stack import fake_stack

pytestmark = pytest.mark.ros


def test_param_get_set_refuse_describe_dump(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("ankle_controller") as stack:
        node = stack.nodes["ankle_controller"]
        assert ctl("param", "list", "ankle_controller") == 0
        names = capsys.readouterr().out.split()
        assert {"gain", "clock", "use_sim_time"} <= set(names)

        assert ctl("param", "get", "ankle_controller", "gain") == 0
        assert capsys.readouterr().out.strip() == "1.0"

        # An int on the command line sets a double parameter (coerced to its type).
        assert ctl("param", "set", "ankle_controller", "gain", "5") == 0
        assert capsys.readouterr().out.strip() == "/ankle_controller: gain = 5.0 (was 1.0)"
        assert node.get_parameter("gain").value == 5.0

        # Refused by the node (here rclpy's descriptor range check): its reason verbatim,
        # exit 2, value unchanged.
        assert ctl("param", "set", "ankle_controller", "gain", "50") == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(
            "exo-pantoe-ctl: /ankle_controller refused gain = 50.0: Parameter gain out of range"
        )
        assert len(err.splitlines()) == 1
        assert node.get_parameter("gain").value == 5.0

        # Refused by the node's on-set-parameters callback (common.params): verbatim too.
        assert ctl("param", "set", "ankle_controller", "clock", "walking") == 2
        assert capsys.readouterr().err.strip() == (
            "exo-pantoe-ctl: /ankle_controller refused clock = walking: "
            "clock: 'walking' is not one of 'realtime', 'lockstep'"
        )

        assert ctl("param", "set", "ankle_controller", "gain", "abc") == 2
        assert "gain: expected a number (double), got 'abc'" in capsys.readouterr().err

        assert ctl("param", "get", "ankle_controller", "no_such") == 2
        assert "/ankle_controller has no parameter 'no_such'" in capsys.readouterr().err

        assert ctl("param", "describe", "ankle_controller", "gain") == 0
        out = capsys.readouterr().out
        assert "type: double" in out
        assert "description: stiffness gain [-]" in out
        assert "range: [0, 10]" in out

        assert ctl("param", "dump", "ankle_controller") == 0
        doc = yaml.safe_load(capsys.readouterr().out)
        p = doc["ankle_controller"]["ros__parameters"]
        assert p["gain"] == 5.0
        assert p["clock"] == "realtime"
