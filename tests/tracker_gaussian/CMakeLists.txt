sextant_test(tracker_gaussian_test SOURCES test_gaussian.cpp
  DEPS sextant::gaussian sextant::allocation_counter TIMEOUT 60)
