# The paper's first experimental case (Fig. 11a): the segmented foot fixed so that it acts as a
# single rigid plate. The toe is locked in the plant, no toe controller runs, and the HAL expects
# no toe command (the toe motor is held open circuit). The ankle assists.
name: rigid_plate
description: "Fig. 11a: foot locked as a single rigid plate; ankle assists"
strides: 20
seed: 1
clock: lockstep
speed: 1.1
nodes: [hardware_node, gait_phase_detector, ankle_controller, recorder]
expected_commands: [ankle]
parameters:
  hardware_node:
    sim.rigid_plate: true
