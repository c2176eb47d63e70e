PixelRect px
int32 area_px
Vec3 center_m
float64 length_m
float64 width_m
