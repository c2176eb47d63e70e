int64 stamp_ns
uint64 seq
Vec3 tcp_vel_mps
float64 speed_scale
uint8 command
uint8 mode
int64 source_stamp_ns
