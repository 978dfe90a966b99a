# tracker daemon: image_t -> sextant::ball_detector -> sextant::kalman::BallTracker -> detections + track.
add_library(sextant_tracker_daemon_lib STATIC src/png_decoder.cpp src/frame_input.cpp)
target_include_directories(sextant_tracker_daemon_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_tracker_daemon_lib PUBLIC sextant::ball_detector sextant::lcmtypes ZLIB::ZLIB
  opencv_core opencv_imgcodecs)
sextant_target_warnings(sextant_tracker_daemon_lib)
add_library(sextant::tracker_daemon_lib ALIAS sextant_tracker_daemon_lib)

add_executable(sextant-tracker src/main.cpp)
target_link_libraries(sextant-tracker PRIVATE sextant::tracker_daemon_lib sextant::io_color_model sextant::kalman
  sextant::daemon_runtime)
sextant_target_warnings(sextant-tracker)
