# tracker daemon: PNG decoder and frame checks (unit), lockstep / in-process / live runs on
# w2/training6 (through the built executables).
sextant_test(test_tracker_daemon
  SOURCES test_tracker_daemon.cpp test_tracker_frame_input.cpp
  DEPS sextant::tracker_daemon_lib sextant::io_color_model sextant::kalman sextant::allocation_counter
       sextant::lcmtypes PkgConfig::LCM opencv_core opencv_imgproc opencv_imgcodecs
  TIMEOUT 300)
add_dependencies(test_tracker_daemon sextant-tracker sextant-train-color sextant-log-convert sextant-logplayer
  sextant-track-render)
# The daemon's detector + tracker configuration scored on training5 / training6 / testing against
# the model-independent ball references in reference/ (figures in daemons/tracker/README.md).
sextant_test(test_tracker_out_of_sample
  SOURCES test_tracker_out_of_sample.cpp test_tracker_config.cpp
  DEPS sextant::tracker_daemon_lib sextant::io_color_model sextant::kalman opencv_core opencv_imgcodecs
  TIMEOUT 120)
add_dependencies(test_tracker_out_of_sample sextant-train-color)
