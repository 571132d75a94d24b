# gait_phase_detector: every parameter with its default (docs/gait_phase.md explains each).
# Forces are fractions of body weight (BW = body_mass * 9.80665 N); the node refuses, at
# configure, any value outside its range, naming the field.
gait_phase_detector:
  ros__parameters:
    clock: realtime            # realtime | lockstep (lockstep: one GaitPhase per tick)
    heartbeat_ticks: 10        # realtime: republish an unchanged phase this often [ticks]
    phase_stale_ticks: 50      # the controllers' staleness limit; heartbeat_ticks < half of it
    pair_toe: false            # also wait for /exo/toe/sea_state of each tick
    diagnostics_period: 1.0    # [s of sample time]
    body_mass: 75.0            # [kg]
    sensor_set: fsr3           # fsr3 (heel/forefoot/toe FSRs) | load_cell (total load + ankle angle)
    contact_on_bw: 0.05        # HS: foot load rises above [BW]
    contact_off_bw: 0.01       # TO: foot load falls below [BW]
    heel_on_bw: 0.05           # heel loaded above [BW]
    heel_off_bw: 0.02          # HO: heel load falls below [BW]
    forefoot_on_bw: 0.05       # FF: forefoot load rises above [BW]
    forefoot_off_bw: 0.025     # forefoot hysteresis release [BW]
    valley_margin_bw: 0.03     # MS: rise above the load valley that confirms it [BW]
    load_filter_hz: 25.0       # low-pass of the load for the MS valley [Hz]
    angle_filter_hz: 15.0      # low-pass of the ankle angle [Hz]
    ff_angle_margin: 0.01      # load_cell FF: turn back from the loading plantarflexion peak [rad]
    ho_rise_fraction: 0.5      # no heel signal: HO at this share of the climb out of the MS valley
    fallback_ms_percent: 30.0  # no valley found: MS at this % of the stride
    fallback_ho_percent: 39.0  # no heel signal and no valley: HO at this % of the stride
    extrapolate_onset: true    # back-date HS/FF to the extrapolated load onset
    confirm_time: 0.002        # a crossing must persist this long [s]
    min_phase_fraction: 0.03   # minimum time in a stance phase [stride fraction]
    min_phase_time: 0.015      # ... but at least [s]
    min_swing_fraction: 0.15   # minimum swing before the next HS [stride fraction]
    min_swing_time: 0.08       # ... but at least [s]
    initial_stride_time: 1.1   # before any stride is measured [s]
    stride_average_count: 3    # strides in the running stride-time average
    min_stride_time: 0.3       # HS-HS intervals outside [min, max] do not enter the average [s]
    max_stride_time: 4.0
    stall_strides: 3.0         # no event for this many average strides -> UNKNOWN
    stall_min_time: 3.0        # ... but at least [s]
    stuck_time: 0.5            # a loaded force or the angle bit-identical this long -> UNKNOWN [s]
    stuck_tolerance: 0.0       # [N or rad]
    max_load_bw: 4.0           # readings outside [min_load_bw, max_load_bw] BW -> UNKNOWN
    min_load_bw: -0.3
