sextant_benchmark(bench_mapper_2d
  SOURCES bench_mapper_2d.cpp
  DEPS sextant::occupancy_grid sextant::datasets sextant::octomap)
sextant_benchmark(bench_mapper_3d
  SOURCES bench_mapper_3d.cpp
  DEPS sextant::octree_mapping sextant::lidar3d_simulator sextant::map_tools)
