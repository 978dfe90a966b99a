sextant_benchmark(tracker_bench_kalman SOURCES bench_kalman.cpp DEPS sextant::kalman opencv_core opencv_video)
sextant_benchmark(tracker_bench_ball_tracker SOURCES bench_ball_tracker.cpp DEPS sextant::kalman)
if(TARGET tracker_bench_ball_tracker)
  # w2_ball_csv_config.hpp: the course data's tracker fit, kept with the tests that check it.
  target_include_directories(tracker_bench_ball_tracker PRIVATE ${PROJECT_SOURCE_DIR}/tests/tracker_kalman)
endif()
sextant_benchmark(tracker_bench_em SOURCES bench_em.cpp DEPS sextant::gmm opencv_core opencv_ml)
sextant_benchmark(tracker_bench_detector SOURCES bench_detector.cpp
  DEPS sextant::ball_detector opencv_core opencv_ml opencv_imgproc opencv_imgcodecs)
