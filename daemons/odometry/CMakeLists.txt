# odometry daemon (sextant-odometry): wheel ticks (+ IMU yaw rate) -> ODOMETRY through
# sextant::wheel_odometry. The library holds everything but main() so the tests use the pieces.
add_library(sextant_odometry_daemon_lib STATIC src/odometry_config.cpp src/odometry_pipeline.cpp)
target_include_directories(sextant_odometry_daemon_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_odometry_daemon_lib
  PUBLIC sextant::wheel_odometry sextant::daemon_runtime sextant::lcmtypes)
sextant_target_warnings(sextant_odometry_daemon_lib)
add_library(sextant::odometry_daemon_lib ALIAS sextant_odometry_daemon_lib)

add_executable(sextant-odometry src/main.cpp)
target_link_libraries(sextant-odometry PRIVATE sextant::odometry_daemon_lib)
sextant_target_warnings(sextant-odometry)
