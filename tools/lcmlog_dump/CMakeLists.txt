# sextant-lcmlog-dump: every message of LCM logs decoded by the generated C++ types, one JSON line
# each (for jq, diff, and the Python reader's agreement test).
add_executable(sextant-lcmlog-dump src/lcmlog_dump_main.cpp)
target_link_libraries(sextant-lcmlog-dump PRIVATE sextant::io_lcm_log sextant::io_params sextant::lcmtypes ZLIB::ZLIB)
sextant_lcm_dump_tables(sextant-lcmlog-dump)
sextant_target_warnings(sextant-lcmlog-dump)
