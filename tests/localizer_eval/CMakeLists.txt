sextant_test(test_localizer_eval
  SOURCES test_trajectory_eval.cpp test_localizer_trials.cpp
  DEPS sextant::trajectory_eval
  TIMEOUT 300)
# The MRPT peer of the localizer evaluation, only with -DSEXTANT_WITH_MRPT=ON.
if(SEXTANT_WITH_MRPT)
  sextant_test(test_mrpt_peer
    SOURCES test_mrpt_peer.cpp
    DEPS sextant::trajectory_eval_mrpt
    TIMEOUT 120)
endif()
