# Controller sections for the paper's third case (Fig. 11c): the toe joint is active. The toe
# controller holds the nut from heel off (Spring 2 extends as the toe bends), pulls through
# Spring 2 from the push-off trigger to toe off, holds the nut again after toe off so Spring 2
# returns its energy to the toe, then goes neutral (expected_commands: [ankle, toe]).
# Both controllers run their shipped defaults; overrides go here.
ankle_controller:
  ros__parameters: {}
toe_controller:
  ros__parameters: {}
