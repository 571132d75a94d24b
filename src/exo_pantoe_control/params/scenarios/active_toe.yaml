# The paper's third case (Fig. 11c): the toe joint is active: its motor holds the nut while the
# toe bends (Spring 2 stores energy) and pulls through Spring 2 at toe-off. The ankle assists.
name: active_toe
description: "Fig. 11c: toe held while bending, active push-off at toe-off; ankle assists"
strides: 20
seed: 1
clock: lockstep
speed: 1.1
nodes: [hardware_node, gait_phase_detector, ankle_controller, toe_controller, recorder]
expected_commands: [ankle, toe]
parameters:
  hardware_node:
    sim.rigid_plate: false
