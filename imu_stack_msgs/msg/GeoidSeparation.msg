# Geoid separation (geoid height N) at the receiver's position: how far the WGS 84
# ellipsoid lies below mean sea level there (N = ellipsoidal height - MSL height).
# Published by gps_nmea_bridge_node on gps/geoid_separation with every gps/fix that has a
# position, same header. MSL altitude = gps/fix altitude - geoid_separation_m always: with
# SOURCE_NONE the separation is 0 and gps/fix altitude is the receiver's MSL altitude.
std_msgs/Header header
float64 geoid_separation_m  # m; 0 with SOURCE_NONE
uint8 SOURCE_NONE=0         # neither the receiver nor a geoid model gave it
uint8 SOURCE_RECEIVER=1     # GGA field 11 (this epoch's, or the receiver's last one)
uint8 SOURCE_MODEL=2        # GeographicLib geoid model (~geoid_model) at the fix
uint8 source
