# Altitude.msg: the fused altitude published by baro_altitude_node.
add_message_files(DIRECTORY msg FILES Altitude.msg)
generate_messages(DEPENDENCIES std_msgs)
