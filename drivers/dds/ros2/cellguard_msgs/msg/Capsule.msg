# core::Capsule (convention 2): link capsule a-b, radius, measured end velocities and velocity
# maps (3x3 row-major, end velocity per unit commanded TCP velocity); flags bit 0 = maps valid.
Vec3 a_m
Vec3 b_m
float64 radius_m
Vec3 vel_a_mps
Vec3 vel_b_mps
float64[9] map_a
float64[9] map_b
uint32 flags
