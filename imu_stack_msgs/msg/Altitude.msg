# Fused altitude from barometer and GPS (baro_altitude node).
# All quantities SI (REP 103); heights positive up.
std_msgs/Header header
float64 altitude_msl_m              # fused altitude above mean sea level
float64 altitude_msl_variance_m2
float64 altitude_relative_m         # above the start point
float64 vertical_speed_mps          # positive up
float64 vertical_speed_variance_m2ps2
float64 baro_bias_m                 # estimated barometer bias (weather + heating drift)
uint8 SOURCE_BLEND=0
uint8 SOURCE_BARO_ONLY=1
uint8 SOURCE_GPS_ONLY=2
uint8 source
# --- additions (after the agreed fields) ---
float64 baro_bias_variance_m2       # variance of baro_bias_m
uint32 gps_rejected_count           # GPS fixes rejected by innovation gating since start
