sextant_test(test_localizer_eval
  SOURCES test_trajectory_eval.cpp
  DEPS sextant::trajectory_eval
  TIMEOUT 120)
