lost_total: 0
lost_before_first_total: 0
ticks_skipped_max: 0
topics:
  /diagnostics:
    received: 46
  /exo/ankle/controller_state:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/ankle/motor_command:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/ankle/sea_state:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/estop:
    received: 0
  /exo/foot_sensors:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/gait_phase:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/sim/ground_truth:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/toe/controller_state:
    received: 4687
    first_seq: 0
    last_seq: 4686
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/toe/motor_command:
    received: 4687
    first_seq: 0
    last_seq: 4686
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /exo/toe/sea_state:
    received: 4688
    first_seq: 0
    last_seq: 4687
    lost_before_first: 0
    lost: 0
    out_of_order: 0
    tick_gaps: 0
    ticks_skipped: 0
  /joint_states:
    received: 4688
