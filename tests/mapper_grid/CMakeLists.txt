sextant_test(test_mapper_grid
  SOURCES test_bresenham.cpp test_bresenham4.cpp test_free_run_update.cpp test_occupancy_grid.cpp
          test_floor_plan_recovery.cpp
          test_default_traversal_intel.cpp
  DEPS sextant::occupancy_grid sextant::allocation_counter sextant::datasets
  TIMEOUT 120)

# The row-update test again on the portable path that builds without SSE2 (other CPUs, e.g.
# arm64): the same cells, stamps and counts as the cell-by-cell update.
sextant_test(test_mapper_free_run_portable
  SOURCES test_free_run_update.cpp
  DEPS sextant::occupancy_grid
  TIMEOUT 60)
target_compile_options(test_mapper_free_run_portable PRIVATE -U__SSE2__)
# A precompiled header built with __SSE2__ does not serve it (cmake/SextantPch.cmake).
set_target_properties(test_mapper_free_run_portable PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
