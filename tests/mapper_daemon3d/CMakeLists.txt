sextant_test(test_mapper_daemon3d
  SOURCES test_mapper_daemon3d.cpp test_octree_files.cpp
  DEPS sextant::mapper_daemon_lib sextant::map_tools sextant::octree_mapping sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_mapper_daemon3d sextant-mapper sextant-lidar3d-sim)
