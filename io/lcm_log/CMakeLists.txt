# LCM event-log reader: parses the log format itself (no liblcm), bounded by the file size.
sextant_io_library(lcm_log SOURCES src/lcm_log_reader.cpp)
