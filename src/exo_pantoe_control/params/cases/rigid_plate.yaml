# Controller sections for the paper's first case (Fig. 11a): the segmented foot fixed as a single
# rigid plate. The toe is locked in the plant (hardware_node sim.rigid_plate: true), no toe
# controller runs and the HAL expects no toe command (expected_commands: [ankle]). The ankle
# assists with its shipped defaults (params/ankle_controller.yaml); overrides go here.
ankle_controller:
  ros__parameters: {}
