sextant_test(test_mapper_daemon
  SOURCES test_mapper_daemon.cpp
  DEPS sextant::mapper_daemon_lib sextant::map_tools sextant::map_io sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_mapper_daemon mapper)
