sextant_test(test_localizer_core
  SOURCES
    test_distance_transform.cpp
    test_global_search.cpp
    test_likelihood_lanes.cpp
    test_mode_finder.cpp
    test_motion_resampling.cpp
    test_particle_filter.cpp
  DEPS sextant::particle_filter sextant::allocation_counter
  TIMEOUT 120)
