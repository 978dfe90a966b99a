# Particle-filter (Monte Carlo) localization on a 2D grid map: motion/measurement models,
# exact distance transform, resampling, KLD adaptation, augmented-MCL recovery.
sextant_core_library(particle_filter
  SOURCES
    src/bin_table.cpp
    src/distance_transform.cpp
    src/measurement_model.cpp
    src/mode_finder.cpp
    src/motion_model.cpp
    src/odometry_buffer.cpp
    src/particle_estimate.cpp
    src/particle_filter.cpp
    src/systematic_resampling.cpp)
