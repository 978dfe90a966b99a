sextant_test(test_mapper_grid
  SOURCES test_bresenham.cpp test_bresenham4.cpp test_free_run_update.cpp test_occupancy_grid.cpp
          test_floor_plan_recovery.cpp
          test_default_traversal_intel.cpp
  DEPS sextant::occupancy_grid sextant::allocation_counter sextant::datasets
  TIMEOUT 120)
