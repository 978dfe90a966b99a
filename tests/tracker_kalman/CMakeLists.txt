# Kalman core tests, split into light translation units (the oracles use naive_matrix.hpp rather
# than Eigen's dynamic decompositions: see its header comment).
sextant_test(tracker_kalman_test SOURCES test_kalman_filter.cpp test_kalman_dense_oracle.cpp test_kalman_opencv.cpp
  test_kalman_consistency.cpp test_kalman_structured.cpp test_ball_tracker.cpp test_ball_tracker_imm.cpp
  test_rts_smoother.cpp test_ball_csv.cpp test_ball_csv_heldout.cpp
  DEPS sextant::kalman sextant::allocation_counter opencv_core opencv_video TIMEOUT 120)
