# The paper's second case (Fig. 11b): Motor 2 does not work at all; the toe joint bends
# passively against Spring 2 as the (back-drivable) transmission allows. No toe controller; the
# HAL holds the toe motor open circuit. The ankle assists.
name: passive_toe
description: "Fig. 11b: toe motor off (open circuit), toe bends passively; ankle assists"
strides: 20
seed: 1
clock: lockstep
speed: 1.1
nodes: [hardware_node, gait_phase_detector, ankle_controller, recorder]
expected_commands: [ankle]
parameters:
  hardware_node:
    sim.rigid_plate: false
