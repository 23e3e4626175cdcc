# One raw sample of the board as sent in a D frame, before any calibration
# (board-protocol.md section 4). Fields that the frame did not carry have their
# has_* flag false and value 0.
# header.stamp: board clock mapped onto ROS time.
std_msgs/Header header
uint32 ts_us            # board clock, microseconds since board start (wraps at 2^32)
uint16 n                # board sample counter (wraps at 2^16)
bool has_accel
int32[3] accel_counts   # ADXL345, 3.9 mg/LSB, board axes
bool has_gyro
int32[3] gyro_counts    # ITG-3200, 14.375 LSB per deg/s, board axes
bool has_mag
int32[3] mag_counts     # HMC5883L, 1090 LSB per gauss, board axes
bool has_pressure
float64 pressure_pa     # BMP085 compensated pressure
bool has_temperature
float64 temperature_degc
