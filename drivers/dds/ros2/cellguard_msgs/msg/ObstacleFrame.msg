int64 stamp_ns
uint64 seq
float64 threshold
uint32 flags
uint32 count
uint32 dropped
Obstacle[16] obstacles
