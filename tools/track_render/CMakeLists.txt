# sextant-track-render: detection + track + covariance ellipse overlays on frames (PNG), from the
# cores run here or from the tracker daemon's output log.
add_executable(sextant-track-render src/track_render_main.cpp src/plane_fit.cpp)
target_link_libraries(sextant-track-render PRIVATE sextant::io_params sextant::map_picture sextant::io_color_model sextant::kalman sextant::lcmtypes
  PkgConfig::LCM opencv_core opencv_imgproc opencv_imgcodecs)
sextant_target_warnings(sextant-track-render)
