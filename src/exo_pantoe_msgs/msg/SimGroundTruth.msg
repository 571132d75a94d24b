# What only the simulator knows, on /exo/sim/ground_truth, one per HAL tick.
# Events and phases use GaitPhase's constants and DESIGN.md's definitions, applied to the
# noise-free contact model.
std_msgs/Header header          # stamp: HAL clock [s]
uint64 seq                      # per-topic publication counter, contiguous from 0 [-]
uint64 tick                     # HAL tick [-]
uint8 phase                     # true GaitPhase.PHASE_*
uint8 event                     # GaitPhase.EVENT_* that happened during this tick, EVENT_NONE otherwise
uint32 stride                   # true stride index (heel strikes since start) [-]
float64 cycle_percent           # true position in the gait cycle [%]
float64 speed                   # walking speed commanded by the scenario [m/s]
float64 stride_time             # duration of the current stride [s]
float64 ankle_angle_intended    # wearer's intended ankle angle [rad]
float64 toe_angle_intended      # wearer's intended toe angle [rad]
float64 ankle_angle             # true ankle angle [rad]
float64 toe_angle               # true toe angle [rad]
float64 ankle_device_torque     # true device torque on the ankle [N m]
float64 toe_device_torque       # true device torque on the toe [N m]
float64 ankle_wearer_torque     # torque of the wearer's joint impedance on the ankle [N m]
float64 toe_wearer_torque       # torque of the wearer's joint impedance on the toe [N m]
float64 ankle_moment_demand     # biological ankle moment of normal walking at this instant [N m]
float64 vertical_grf            # true vertical ground reaction force [N]
float64 center_of_pressure      # true centre of pressure from the heel end [m]
