Vec3 pos_m
float32 u_px
float32 v_px
float32 confidence
bool valid
