# gps_nmea_bridge_node: NMEA 0183 -> gps/fix, gps/vel(_cov), gps/heading, gps/course, gps/time_reference. Loaded into
# the node's private namespace (<rosparam command="load" file=".../config/gps.yaml"/>).
# Every key is optional; the default is given after "Default". Units in the names.
# Full description: gps_nmea_bridge/README.md.

frame_id: gps              # header.frame_id of all outputs. Default gps

# Input: empty port = the board driver's gps/nmea_sentence topic; a device path = read
# the GPS from that serial port (reopened with a back-off of at most 1 s after a loss).
port: ""                   # Default "" (topic)
baud: 9600                 # baud, serial input only (Venus638FLPx default). Default 9600
require_checksum: false    # drop sentences without "*hh". Default false

# Stamps: false = the stamp of the epoch's first sentence (board clock via the driver, or
# the time the bytes were read); true = the receiver's UTC time of the fix.
use_gnss_time: false       # Default false

# Covariance from DOPs when the receiver sends no GST: sigma = DOP * UERE (1 sigma, m).
uere_m: 4.0                # m, autonomous fix (GGA quality 1). Default 4.0
uere_dgps_m: 1.0           # m, DGPS/SBAS (quality 2, 9). Default 1.0
uere_rtk_float_m: 0.5      # m, RTK float (quality 5). Default 0.5
uere_rtk_fixed_m: 0.05     # m, RTK fixed (quality 4). Default 0.05

epoch_timeout_s: 0.3       # s of silence that closes an epoch whose end is not learned yet. Default 0.3
fix_timeout_s: 2.0         # s without sentences (ERROR) / without a fix (WARN) on diagnostics. Default 2.0

# Heading (HDT/THS) on gps/heading, course over ground on gps/course, velocity with
# covariance on gps/vel_cov. NMEA carries no accuracy for any of them.
heading_stddev_rad: 0.02   # rad, 1 sigma of gps/heading's yaw. Default 0.02
velocity_stddev_mps: 0.1   # m/s, 1 sigma per horizontal axis of gps/vel_cov (and the course's). Default 0.1
course_min_speed_mps: 1.0  # m/s, gps/course only at or above this speed. Default 1.0

# Geoid for receivers that send no geoid separation (GeographicLib; needs the model
# installed, e.g. geographiclib-get-geoids egm96-5; else MSL altitude with one warning).
# The separation in use is published on gps/geoid_separation (imu_stack_msgs/GeoidSeparation).
geoid_model: egm96-5       # Default egm96-5
geoid_path: ""             # directory of the geoid files, "" = GeographicLib's default. Default ""
