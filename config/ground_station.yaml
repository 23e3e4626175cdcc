# The ground station's bounds (ground_station/README.md, "Parameters" and "Safety"),
# loaded by launch/ground_station.launch into the node's private namespace.

# Recording (only when the node runs with allow_record:=true): a bag that reaches a
# bound is stopped and closed, and the clients are told why.
record_max_size_mb: 2048      # MB (1e6 bytes) of one bag; <= 0: no limit. Default 2048
record_max_duration_s: 3600   # s of one recording; <= 0: no limit. Default 3600
record_min_free_mb: 1024      # MB that must stay free on record_dir's file system: no start
                              # below it, and a recording stops when it gets there. Default 1024

# Connections (HTTP and WebSocket) from one remote address at once; more are closed at
# accept, so that one host's flood leaves room for the others. Default 16
max_connections_per_address: 16

# The frame console: at most this many frames per second of each code (D, G, E, L) go to
# the page, so that 400 Hz data frames do not crowd out the rest; the answer to a
# request sent from the page always goes. 0: none. Default 20
frame_rate_limit_hz: 20
