# Foot-sole sensors, published by hardware_node once per HAL tick on /exo/foot_sensors.
# Forces are + = load on the sensor; NaN where the device lacks that sensor.
std_msgs/Header header          # stamp: HAL clock at the sample [s]; frame_id: "foot"
uint64 seq                      # per-topic publication counter, contiguous from 0 [-]
uint64 tick                     # HAL tick the sample comes from [-]
float64 heel_force              # heel FSR [N]
float64 forefoot_force          # forefoot (metatarsal heads) FSR [N]
float64 toe_force               # toe (hallux) FSR [N]
float64 vertical_load           # total vertical load under the foot (load cell or FSR sum) [N]
