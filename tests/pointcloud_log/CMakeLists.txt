# sextant-pointcloud-log: folder -> LCM log round trip and error messages.
sextant_test(test_pointcloud_log
  SOURCES test_pointcloud_log.cpp
  DEPS sextant::pointcloud_log sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 60)
add_dependencies(test_pointcloud_log sextant-pointcloud-log)
