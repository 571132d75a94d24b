"""`param list|get|set|describe|dump` against an in-test lifecycle node."""

from __future__ import annotations

from pathlib import Path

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


def test_param_load(ctl: Ctl, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text("ankle_controller:\n  ros__parameters:\n    gain: 2\n    clock: lockstep\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    gain: 50.0\n    clock: realtime\n")
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text("ankle_controller:\n  ros__parameters:\n    gian: 2.0\n")
    with fake_stack("ankle_controller") as stack:
        node = stack.nodes["ankle_controller"]
        assert ctl("param", "load", "ankle_controller", str(good)) == 0
        out = capsys.readouterr().out.splitlines()
        assert out == ["/ankle_controller: clock = lockstep", "/ankle_controller: gain = 2.0"]
        assert node.get_parameter("gain").value == 2.0
        assert ctl("param", "load", "ankle_controller", str(good)) == 0
        assert "/ankle_controller: gain = 2.0 (unchanged)" in capsys.readouterr().out

        # Each value is set on its own: the good one lands, the refused one is named.
        assert ctl("param", "load", "ankle_controller", str(bad)) == 2
        captured = capsys.readouterr()
        assert "/ankle_controller: clock = realtime" in captured.out
        assert "refused gain = 50.0: Parameter gain out of range" in captured.err
        assert node.get_parameter("gain").value == 2.0
        assert node.get_parameter("clock").value == "realtime"

        assert ctl("param", "load", "ankle_controller", str(unknown)) == 2
        assert "has no parameter(s) gian" in capsys.readouterr().err
        assert ctl("param", "load", "ankle_controller", str(tmp_path / "none.yaml")) == 2
        assert "No such file or directory" in capsys.readouterr().err
