sextant_test(test_grid_raycast SOURCES test_grid_raycast.cpp DEPS sextant::grid_raycast sextant::allocation_counter)
# Exact caster vs OpenCV's LineIterator on the simulator's floor plan (same rays, same process).
sextant_benchmark(bench_grid_raycast SOURCES bench_grid_raycast.cpp
  DEPS sextant::grid_raycast sextant::simulator opencv_core opencv_imgproc)
