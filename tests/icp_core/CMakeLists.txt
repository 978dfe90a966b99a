sextant_test(test_icp_core SOURCES test_kd_tree.cpp test_registration.cpp test_correspondence_cache.cpp
  DEPS sextant::icp sextant::allocation_counter TIMEOUT 120)
