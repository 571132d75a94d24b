rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 4687000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 46924
  topics_with_message_count:
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
    message_count: 46
  - topic_metadata:
      name: /exo/ankle/controller_state
      type: exo_pantoe_msgs/msg/ControllerState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_ef6bfc4d73541054e59c699d705212ad9520f5136115c16031de000b0339bb34
    message_count: 4688
  - topic_metadata:
      name: /exo/ankle/motor_command
      type: exo_pantoe_msgs/msg/MotorCommand
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_d706034dc6ef707628b67a2b2a6bc39a17015cccf8323b89f8ee70d08d1e830a
    message_count: 4688
  - topic_metadata:
      name: /exo/ankle/sea_state
      type: exo_pantoe_msgs/msg/SeaState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_8461c65262eabd0be3aa320dbd4fc7a4bfa0e05bdf98bbe89845e9b83faa0ed3
    message_count: 4688
  - topic_metadata:
      name: /exo/estop
      type: std_msgs/msg/Bool
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9
    message_count: 0
  - topic_metadata:
      name: /exo/foot_sensors
      type: exo_pantoe_msgs/msg/FootSensors
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_2f36ce37806c3ca2fa7e97ca5e3b795f6b9044808473ea4ec2518026b9ce1147
    message_count: 4688
  - topic_metadata:
      name: /exo/gait_phase
      type: exo_pantoe_msgs/msg/GaitPhase
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_2cb18222f121e8ecba9faea25b09d76dacf05b974655c54a98600194acd1343c
    message_count: 4688
  - topic_metadata:
      name: /exo/sim/ground_truth
      type: exo_pantoe_msgs/msg/SimGroundTruth
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_098d46369a612f6f88c981a7ec8f92be1a1ac080c45b2fcede1bc85c21853dd5
    message_count: 4688
  - topic_metadata:
      name: /exo/toe/controller_state
      type: exo_pantoe_msgs/msg/ControllerState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_ef6bfc4d73541054e59c699d705212ad9520f5136115c16031de000b0339bb34
    message_count: 4687
  - topic_metadata:
      name: /exo/toe/motor_command
      type: exo_pantoe_msgs/msg/MotorCommand
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_d706034dc6ef707628b67a2b2a6bc39a17015cccf8323b89f8ee70d08d1e830a
    message_count: 4687
  - topic_metadata:
      name: /exo/toe/sea_state
      type: exo_pantoe_msgs/msg/SeaState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_8461c65262eabd0be3aa320dbd4fc7a4bfa0e05bdf98bbe89845e9b83faa0ed3
    message_count: 4688
  - topic_metadata:
      name: /joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 2000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 4688
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - active_toe_seed1_0.mcap
  files:
  - path: active_toe_seed1_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 4687000000
    message_count: 46924
  custom_data:
    clock: lockstep
    git_commit: cdeb2a741089c2ef6b9fd6fa15341d7be7f47981
    parameters: '{"ankle_controller": {"assistance": 0.1, "blend_time": 0.03, "body_mass":
      75.0, "clock": "lockstep", "force_loop.current_limit": 8.0, "force_loop.derivative_cutoff_hz":
      150.0, "force_loop.friction_feedforward": 1.0, "force_loop.friction_velocity":
      5.0, "force_loop.integrator_limit": 1.0, "force_loop.kd": 0.0012, "force_loop.ki":
      1.0, "force_loop.kp": 0.02, "force_loop.screw_feedforward": 1.0, "force_loop.slack_damping":
      0.0, "force_loop.slack_force": 0.0, "loading.damping_per_kg": 0.02, "loading.equilibrium_angle":
      0.0, "loading.feedforward_per_kg": 0.0, "loading.stiffness_per_kg": 1.0, "mid_stance.damping_per_kg":
      0.02, "mid_stance.equilibrium_angle": 0.0, "mid_stance.feedforward_per_kg":
      0.0, "mid_stance.stiffness_per_kg": 5.1, "nominal_period": 0.001, "phase_stale_ticks":
      50, "push_off.damping_per_kg": 0.01, "push_off.equilibrium_angle": 0.387, "push_off.feedforward_per_kg":
      0.0, "push_off.stiffness_per_kg": 2.2, "swing.damping_per_kg": 0.005, "swing.equilibrium_angle":
      0.0, "swing.feedforward_per_kg": 0.0, "swing.stiffness_per_kg": 0.1, "terminal_stance.damping_per_kg":
      0.02, "terminal_stance.equilibrium_angle": 0.045, "terminal_stance.feedforward_per_kg":
      0.0, "terminal_stance.stiffness_per_kg": 5.1, "torque_limit": 20.0}, "gait_phase_detector":
      {"angle_filter_hz": 15.0, "body_mass": 75.0, "clock": "lockstep", "confirm_time":
      0.002, "contact_off_bw": 0.01, "contact_on_bw": 0.05, "diagnostics_period":
      1.0, "extrapolate_onset": true, "fallback_ho_percent": 39.0, "fallback_ms_percent":
      30.0, "ff_angle_margin": 0.01, "forefoot_off_bw": 0.025, "forefoot_on_bw": 0.05,
      "heartbeat_ticks": 10, "heel_off_bw": 0.02, "heel_on_bw": 0.05, "ho_rise_fraction":
      0.5, "initial_stride_time": 1.1, "load_filter_hz": 25.0, "max_load_bw": 4.0,
      "max_stride_time": 4.0, "min_load_bw": -0.3, "min_phase_fraction": 0.03, "min_phase_time":
      0.015, "min_stride_time": 0.3, "min_swing_fraction": 0.15, "min_swing_time":
      0.08, "pair_toe": false, "phase_stale_ticks": 50, "sensor_set": "fsr3", "stall_min_time":
      3.0, "stall_strides": 3.0, "stride_average_count": 3, "stuck_time": 0.5, "stuck_tolerance":
      0.0, "valley_margin_bw": 0.03}, "hardware_node": {"backend": "sim", "calibration_file":
      "/tmp/tmp.ReFWD6mtBb/.active_toe_20261212-123817_seed1.run/sim_calibration.yaml",
      "calibration_pose": [0.0, 0.0], "clock": "lockstep", "command_timeout": 0.005,
      "diagnostics_rate_hz": 2.0, "expected_commands": ["ankle", "toe"], "lockstep_wait_timeout":
      1.0, "rate_hz": 1000.0, "realtime_priority": 0, "sim.rigid_plate": false, "sim.seed":
      1, "sim.speed": 1.1, "spin_us": 250}, "recorder": {"bag_name": "active_toe_20261212-123817_seed1",
      "chunk_size": 1048576, "clock": "lockstep", "compression": "lz4", "discovery_period":
      0.5, "log_time": "header", "output_dir": "/tmp/tmp.ReFWD6mtBb", "topics": ["/exo",
      "/joint_states", "/diagnostics"]}, "toe_controller": {"assistance": 1.0, "blend_time":
      0.03, "body_mass": 75.0, "clock": "lockstep", "force_loop.current_limit": 3.0,
      "force_loop.derivative_cutoff_hz": 150.0, "force_loop.friction_feedforward":
      1.0, "force_loop.friction_velocity": 5.0, "force_loop.integrator_limit": 0.5,
      "force_loop.kd": 0.0012, "force_loop.ki": 1.0, "force_loop.kp": 0.02, "force_loop.screw_feedforward":
      1.0, "force_loop.slack_damping": 0.002, "force_loop.slack_force": 1.0, "loading.damping_per_kg":
      0.0, "loading.equilibrium_angle": 0.0, "loading.feedforward_per_kg": -0.001,
      "loading.stiffness_per_kg": 0.0, "mid_stance.damping_per_kg": 0.0, "mid_stance.equilibrium_angle":
      0.0, "mid_stance.feedforward_per_kg": -0.001, "mid_stance.stiffness_per_kg":
      0.0, "nominal_period": 0.001, "phase_stale_ticks": 50, "push_off.damping_per_kg":
      0.0, "push_off.equilibrium_angle": 0.0, "push_off.feedforward_per_kg": -0.02,
      "push_off.stiffness_per_kg": 0.0, "swing.damping_per_kg": 0.0, "swing.equilibrium_angle":
      0.0, "swing.feedforward_per_kg": -0.001, "swing.stiffness_per_kg": 0.0, "terminal_stance.damping_per_kg":
      0.0, "terminal_stance.equilibrium_angle": 0.0, "terminal_stance.feedforward_per_kg":
      -0.001, "terminal_stance.stiffness_per_kg": 0.0, "toe.cycle_percent": 58.0,
      "toe.hold_current_limit": 1.2, "toe.hold_kd": 0.01, "toe.hold_kp": 0.5, "toe.min_peak_angle":
      0.08, "toe.peak_drop": 0.02, "toe.release_force": 5.0, "toe.release_timeout":
      0.15, "toe.trigger": "cycle_percent", "torque_limit": 3.0}}'
    scenario: '{"clock": "lockstep", "description": "Fig. 11c: toe held while bending,
      active push-off at toe-off; ankle assists", "expected_commands": ["ankle", "toe"],
      "name": "active_toe", "nodes": ["hardware_node", "gait_phase_detector", "ankle_controller",
      "toe_controller", "recorder"], "parameters": {"hardware_node": {"sim.rigid_plate":
      false}}, "seed": 1, "source": "/work/main/install/exo_pantoe_control/share/exo_pantoe_control/params/scenarios/active_toe.yaml",
      "speed": 1.1, "speed_schedule": [], "strides": 3}'
    seed: '1'
  ros_distro: jazzy
