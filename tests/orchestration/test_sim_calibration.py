"""The shipped calibration of the simulated device equals the simulator's sensor offsets."""

from __future__ import annotations

from exo_pantoe_control.hardware.calibration import Calibration
from exo_pantoe_control.orchestration.scenario import params_dir
from exo_pantoe_sim.sensors import DEFAULT_SENSORS


def test_shipped_sim_calibration_matches_the_simulator() -> None:
    cal = Calibration(("ankle", "toe"))
    cal.load(params_dir() / "sim_calibration.yaml")
    assert cal.calibrated
    for joint, sensors in DEFAULT_SENSORS.items():
        assert cal.offsets[joint].encoder_counts == sensors.encoder_offset_counts
        assert cal.offsets[joint].spring_deflection == sensors.deflection_offset
