# Encoder and spring-sensor zero offsets of the *simulated* EXO-PANTOE 1 (the sim backend's
# default sensors, exo_pantoe_sim/sensors.py DEFAULT_SENSORS), as the calibrate service would
# store them for a real device. The orchestrator copies this into each run directory and points
# hardware_node's calibration_file at the copy. tests/sim/test_sim_calibration.py keeps it equal
# to the simulator's offsets.
format: exo_pantoe calibration v1
offsets:
  ankle:
    encoder_counts: 12345
    spring_deflection: 0.0003
  toe:
    encoder_counts: -4321
    spring_deflection: -0.0002
