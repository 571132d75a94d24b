"""Fast mode's composition refuses what the nodes would refuse, naming the node and field."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from exo_pantoe_control.common import topics
from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration.compose import compose
from exo_pantoe_control.orchestration.errors import OrchestrationError
from exo_pantoe_control.orchestration.run import fixed_parameters


def _params(tmp_path: Path, hal: dict[str, Any]) -> dict[str, dict[str, Any]]:
    s = scen.load("rigid_plate")
    fixed = fixed_parameters(s, tmp_path / "bag")
    params = {n: dict(scen.node_parameters(s, n, fixed.get(n, {}))) for n in s.nodes}
    params[topics.HARDWARE_NODE].update(hal)
    return params


def test_composes_the_scenarios_objects(tmp_path: Path) -> None:
    comp = compose(_params(tmp_path, {}))
    assert list(comp.controllers) == ["ankle"] and comp.detector is not None
    comp.core.close()


@pytest.mark.parametrize(
    ("hal", "fragment"),
    [
        # the simulator's own parameter: refused by the backend, not a traceback
        ({"sim.noise_scale": -1.0}, "hardware_node: configure refused: backend 'sim': "),
        ({"rate_hz": 5.0}, "hardware_node: parameter refused: command_timeout"),
    ],
)
def test_a_refused_hal_parameter_names_the_node(
    tmp_path: Path, hal: dict[str, Any], fragment: str
) -> None:
    with pytest.raises(OrchestrationError) as err:
        compose(_params(tmp_path, hal))
    assert str(err.value).startswith(fragment), err.value
