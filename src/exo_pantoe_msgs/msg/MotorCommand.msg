# A controller's answer to one SeaState sample, on /exo/<joint>/motor_command.
uint8 MODE_DISABLED=0           # open circuit: no current is driven (a valid answer)
uint8 MODE_CURRENT=1            # drive `current`

std_msgs/Header header          # stamp: HAL clock of the sample answered [s]; frame_id: joint name
uint64 seq                      # per-topic publication counter, contiguous from 0 [-]
uint64 answers_tick             # tick of the SeaState sample this command answers [-]
uint8 mode                      # MODE_*
float64 current                 # winding current set-point [A] (ignored when DISABLED)
