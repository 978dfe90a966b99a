sextant_test(test_mapper_lidar3d
  SOURCES test_lidar3d_graph2tree.cpp
  DEPS sextant::lidar3d_simulator sextant::octree_mapping sextant::map_tools sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_mapper_lidar3d sextant-lidar3d-sim)
