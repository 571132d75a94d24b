# Debug state of one SEA impedance controller, on /exo/<joint>/controller_state, one per command.
std_msgs/Header header          # stamp: HAL clock of the sample answered [s]; frame_id: joint name
uint64 seq                      # per-topic publication counter, contiguous from 0 [-]
uint64 tick                     # tick of the SeaState sample answered [-]
uint8 phase                     # GaitPhase.PHASE_* used
bool transparent                # true when phase UNKNOWN or stale: zero interaction torque
bool phase_stale                # the phase was older than phase_stale_ticks (realtime only)
float64 assistance              # assistance level applied [-]
float64 stiffness               # blended k [N m/rad]
float64 damping                 # blended b [N m s/rad]
float64 equilibrium_angle       # blended theta_eq [rad]
float64 feedforward_torque      # blended feedforward [N m]
float64 joint_angle             # from the sample [rad]
float64 joint_velocity          # from the sample [rad/s]
float64 desired_torque          # impedance law output, after clamps [N m]
float64 measured_torque         # joint torque from the sample [N m]
float64 desired_spring_force    # desired_torque / moment_arm [N]
float64 measured_spring_force   # from the sample [N]
float64 force_error             # desired - measured spring force [N]
float64 p_term                  # force-loop proportional current [A]
float64 i_term                  # force-loop integral current [A]
float64 d_term                  # force-loop derivative current [A]
float64 feedforward_current     # screw-load and friction feedforward current [A]
float64 commanded_current       # current set-point sent, after limits [A]
bool saturated                  # the current set-point was clipped (integrator held)
