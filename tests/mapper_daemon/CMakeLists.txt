sextant_test(test_mapper_daemon
  SOURCES test_mapper_daemon.cpp test_mapper_kill.cpp test_mapper_vs_offline.cpp
  DEPS sextant::mapper_daemon_lib sextant::map_tools sextant::map_io sextant::lcmtypes PkgConfig::LCM ZLIB::ZLIB
  TIMEOUT 300)
# The daemon, and for the Intel comparison the log converter and the offline mapping tool.
add_dependencies(test_mapper_daemon mapper sextant-log-convert sextant-map-from-carmen)

# Time jumps on the mapper's inputs (the runtime's TimeGuard and the mapper's on_time_jump hook).
sextant_test(test_mapper_time_jumps
  SOURCES test_mapper_time_jumps.cpp
  DEPS sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
target_compile_definitions(test_mapper_time_jumps PRIVATE SEXTANT_MAPPER_EXE="$<TARGET_FILE:mapper>")
add_dependencies(test_mapper_time_jumps mapper)
