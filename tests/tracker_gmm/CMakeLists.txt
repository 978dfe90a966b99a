sextant_test(tracker_gmm_test SOURCES test_em_trainer.cpp test_em_vs_opencv.cpp
  DEPS sextant::gmm sextant::allocation_counter opencv_core opencv_ml TIMEOUT 120)
