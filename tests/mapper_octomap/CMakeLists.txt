sextant_test(test_mapper_grid_vs_octomap
  SOURCES test_grid_vs_octomap.cpp
  DEPS sextant::occupancy_grid sextant::datasets sextant::octomap
  TIMEOUT 600)
