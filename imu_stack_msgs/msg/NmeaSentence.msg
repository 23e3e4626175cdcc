# One NMEA 0183 sentence as the GPS receiver sent it (forwarded from the board's G
# frames). Same layout as nmea_msgs/Sentence, which Debian does not package.
# header.stamp: the board's clock at the frame, mapped onto ROS time.
# header.frame_id: the GPS antenna frame (~gps_frame_id, default "gps").
std_msgs/Header header
# The sentence verbatim, from '$' to the checksum, without CR LF.
string sentence
