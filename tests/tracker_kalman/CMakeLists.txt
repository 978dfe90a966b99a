sextant_test(tracker_kalman_test SOURCES test_kalman_filter.cpp test_ball_tracker.cpp test_rts_smoother.cpp
  test_ball_csv.cpp
  DEPS sextant::kalman sextant::allocation_counter opencv_core opencv_video TIMEOUT 120)
