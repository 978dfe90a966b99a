sextant_test(test_mapper_octree
  SOURCES test_octree_mapper.cpp
  DEPS sextant::octree_mapping sextant::map_tools
  TIMEOUT 300)
