# sextant-odometry-calibrate: wheel radii and track width by least squares against a reference
# motion (ground truth in an LCM log, or ICP of a BreezySLAM log's scans).
add_library(sextant_odometry_calibration STATIC
  src/breezyslam_log.cpp src/calibration_inputs.cpp src/wheel_calibration.cpp)
target_include_directories(sextant_odometry_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_odometry_calibration
  PUBLIC Eigen3::Eigen
  PRIVATE sextant::lidar_odometry sextant::wheel_odometry sextant::daemon_runtime sextant::lcmtypes
          PkgConfig::LCM)
sextant_target_warnings(sextant_odometry_calibration)
add_library(sextant::odometry_calibration ALIAS sextant_odometry_calibration)

add_executable(sextant-odometry-calibrate src/calibrate_main.cpp)
target_link_libraries(sextant-odometry-calibrate
  PRIVATE sextant::odometry_calibration sextant::io_params)
sextant_target_warnings(sextant-odometry-calibrate)
