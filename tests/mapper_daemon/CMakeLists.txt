sextant_test(test_mapper_daemon
  SOURCES test_mapper_daemon.cpp test_mapper_kill.cpp test_mapper_vs_offline.cpp
  DEPS sextant::mapper_daemon_lib sextant::map_tools sextant::map_io sextant::lcmtypes PkgConfig::LCM ZLIB::ZLIB
  TIMEOUT 300)
# The daemon, and for the Intel comparison the log converter and the offline mapping tool.
add_dependencies(test_mapper_daemon sextant-mapper sextant-log-convert sextant-map-from-carmen)
