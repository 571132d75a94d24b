# Controller sections for the paper's second case (Fig. 11b): Motor 2 does not work at all. No toe
# controller runs; the HAL holds the toe motor open circuit (expected_commands: [ankle]) and the
# toe bends against Spring 2 as the transmission allows (back-drivable by default: the nut is
# pushed back, so Spring 2 stores little; with sim.self_locking: true it stores what it is bent).
# The ankle assists with its shipped defaults.
ankle_controller:
  ros__parameters: {}
