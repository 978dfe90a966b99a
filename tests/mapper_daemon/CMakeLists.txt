sextant_test(test_mapper_daemon
  SOURCES test_mapper_daemon.cpp test_mapper_kill.cpp test_mapper_vs_offline.cpp test_mapper_allocations.cpp test_mapper_snapshot.cpp
  DEPS sextant::mapper_daemon_lib sextant::map_tools sextant::io_map sextant::lcmtypes PkgConfig::LCM ZLIB::ZLIB
  TIMEOUT 300)
# The daemon, and for the Intel comparison the log converter and the offline mapping tool.
add_dependencies(test_mapper_daemon sextant-mapper sextant-log-convert sextant-map-from-carmen)

# Hostile inputs of the mapper: time jumps (the runtime's TimeGuard and the mapper's on_time_jump
# hook), repeated scans, impossible scan geometry and headings.
sextant_test(test_mapper_hostile_inputs
  SOURCES test_mapper_hostile_inputs.cpp
  DEPS sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
target_compile_definitions(test_mapper_hostile_inputs PRIVATE SEXTANT_MAPPER_EXE="$<TARGET_FILE:sextant-mapper>")
add_dependencies(test_mapper_hostile_inputs sextant-mapper)
