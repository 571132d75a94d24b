"""The pure status flags equal the SeaState message constants."""

from __future__ import annotations

import pytest

from exo_pantoe_control.safety import Status


@pytest.mark.ros
def test_status_bits_equal_seastate_constants() -> None:
    from exo_pantoe_msgs.msg import SeaState

    names = [n for n in dir(SeaState) if n.startswith("STATUS_")]
    msg_bits = {n[len("STATUS_") :]: getattr(SeaState, n) for n in names}
    assert msg_bits == {s.name: int(s) for s in Status}
