# ankle_controller: every parameter with its default (docs/controllers.md explains each).
# Impedance entries are per kg of body mass and are multiplied by body_mass x assistance:
# k = assistance * body_mass * stiffness_per_kg (same for damping and feedforward). Angles in rad,
# ankle + = plantarflexion. The node refuses any value outside its range, naming the field; live
# changes are validated the same way and blend in over blend_time.
ankle_controller:
  ros__parameters:
    clock: realtime                           # clock mode (realtime | lockstep)
    phase_stale_ticks: 50                     # realtime: phase older than this many ticks -> transparent [ticks] [1, 100000]
    nominal_period: 0.001                     # tick period assumed for the first sample [s] [1e-05, 0.1]
    body_mass: 75.0                           # wearer's body mass [kg] [20, 250]
    assistance: 0.1                           # share of the per-kg table the device supplies [-] [0, 1.5]
    blend_time: 0.03                          # parameter blend at a phase change [s] [0, 0.5]
    torque_limit: 20.0                        # |desired joint torque| bound [N m] [0, 200]
    force_loop.kp: 0.02                       # proportional gain [A/N] [0, 1]
    force_loop.ki: 1.0                        # integral gain [A/(N s)] [0, 100]
    force_loop.kd: 0.0012                     # derivative gain [A s/N] [0, 0.1]
    force_loop.derivative_cutoff_hz: 150.0    # derivative filter cut-off [Hz] [1, 1000]
    force_loop.integrator_limit: 1.0          # bound on the integral current [A] [0, 20]
    force_loop.current_limit: 8.0             # controller current set-point bound [A] [0, 20]
    force_loop.screw_feedforward: 1.0         # share of the screw-load feedforward [-] [0, 1.5]
    force_loop.friction_feedforward: 1.0      # share of the friction feedforward [-] [0, 1.5]
    force_loop.friction_velocity: 5.0         # motor speed scale of the friction feedforward's tanh [rad/s] [0.01, 1000]
    loading.stiffness_per_kg: 1.0             # loading: k per kg [N m/(rad kg)] [0, 20]
    loading.damping_per_kg: 0.02              # loading: b per kg [N m s/(rad kg)] [0, 1]
    loading.equilibrium_angle: 0.0            # loading: theta_eq [rad] [-1.6, 1.6]
    loading.feedforward_per_kg: 0.0           # loading: feedforward per kg [N m/kg] [-2, 2]
    mid_stance.stiffness_per_kg: 5.1          # mid_stance: k per kg [N m/(rad kg)] [0, 20]
    mid_stance.damping_per_kg: 0.02           # mid_stance: b per kg [N m s/(rad kg)] [0, 1]
    mid_stance.equilibrium_angle: 0.0         # mid_stance: theta_eq [rad] [-1.6, 1.6]
    mid_stance.feedforward_per_kg: 0.0        # mid_stance: feedforward per kg [N m/kg] [-2, 2]
    terminal_stance.stiffness_per_kg: 5.1     # terminal_stance: k per kg [N m/(rad kg)] [0, 20]
    terminal_stance.damping_per_kg: 0.02      # terminal_stance: b per kg [N m s/(rad kg)] [0, 1]
    terminal_stance.equilibrium_angle: 0.045  # terminal_stance: theta_eq [rad] [-1.6, 1.6]
    terminal_stance.feedforward_per_kg: 0.0   # terminal_stance: feedforward per kg [N m/kg] [-2, 2]
    push_off.stiffness_per_kg: 2.2            # push_off: k per kg [N m/(rad kg)] [0, 20]
    push_off.damping_per_kg: 0.01             # push_off: b per kg [N m s/(rad kg)] [0, 1]
    push_off.equilibrium_angle: 0.387         # push_off: theta_eq [rad] [-1.6, 1.6]
    push_off.feedforward_per_kg: 0.0          # push_off: feedforward per kg [N m/kg] [-2, 2]
    swing.stiffness_per_kg: 0.1               # swing: k per kg [N m/(rad kg)] [0, 20]
    swing.damping_per_kg: 0.005               # swing: b per kg [N m s/(rad kg)] [0, 1]
    swing.equilibrium_angle: 0.0              # swing: theta_eq [rad] [-1.6, 1.6]
    swing.feedforward_per_kg: 0.0             # swing: feedforward per kg [N m/kg] [-2, 2]
