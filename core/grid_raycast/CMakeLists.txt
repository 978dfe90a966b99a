# sextant::grid_raycast: exact ray casting in 2D occupancy grids (simulator, localizer).
sextant_core_library(grid_raycast SOURCES src/grid_raycaster.cpp)
