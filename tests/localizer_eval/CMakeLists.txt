sextant_test(test_localizer_eval
  SOURCES test_trajectory_eval.cpp test_localizer_trials.cpp
  DEPS sextant::trajectory_eval
  TIMEOUT 300)
