Vec3 a_m
Vec3 b_m
float64 radius_m
