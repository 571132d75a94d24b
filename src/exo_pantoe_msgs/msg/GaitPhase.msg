# Gait phase from gait_phase_detector, on /exo/gait_phase (the paper's Section II.A).
uint8 PHASE_UNKNOWN=0
uint8 PHASE_LOADING=1           # HS -> FF
uint8 PHASE_MID_STANCE=2        # FF -> MS
uint8 PHASE_TERMINAL_STANCE=3   # MS -> HO
uint8 PHASE_PUSH_OFF=4          # HO -> TO
uint8 PHASE_SWING=5             # TO -> HS

uint8 EVENT_NONE=0
uint8 EVENT_HS=1                # heel strike: heel load rises
uint8 EVENT_FF=2                # foot flat: forefoot loaded while the heel is
uint8 EVENT_MS=3                # mid-stance: valley of vertical load between its two peaks
uint8 EVENT_HO=4                # heel off: heel unloads
uint8 EVENT_TO=5                # toe off: toe unloads

std_msgs/Header header          # stamp: HAL clock of the samples it was computed from [s]
uint64 seq                      # per-topic publication counter, contiguous from 0 [-]
uint64 tick                     # HAL tick of the samples it was computed from [-]
uint8 phase                     # PHASE_*
uint8 last_event                # EVENT_* most recently detected
uint32 stride_count             # heel strikes since start (or since the last recovery) [-]
float64 last_event_time         # HAL clock time of last_event [s]; NaN before the first event
float64 cycle_percent           # estimated position in the gait cycle [%], 0..100; NaN when unknown
string reason                   # why the phase is UNKNOWN (empty otherwise)
