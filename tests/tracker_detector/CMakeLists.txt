sextant_test(tracker_detector_test SOURCES test_lut_and_detector.cpp test_morphology_blobs.cpp test_course_frames.cpp
  DEPS sextant::ball_detector sextant::allocation_counter opencv_core opencv_imgcodecs TIMEOUT 180)
