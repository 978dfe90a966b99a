# icp-odometry daemon: LCM <-> sextant::lidar_odometry (2D laser scans or 3D point clouds).
add_library(sextant_icp_odometry_daemon_lib STATIC src/odometry_buffer.cpp src/odometry_gate.cpp src/scan_points.cpp src/registration_message.cpp)
target_include_directories(sextant_icp_odometry_daemon_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_icp_odometry_daemon_lib PUBLIC sextant::lidar_odometry sextant::lcmtypes)
sextant_target_warnings(sextant_icp_odometry_daemon_lib)
add_library(sextant::icp_odometry_daemon_lib ALIAS sextant_icp_odometry_daemon_lib)

add_executable(sextant-icp-odometry src/main.cpp)
target_link_libraries(sextant-icp-odometry PRIVATE sextant::icp_odometry_daemon_lib sextant::daemon_runtime)
sextant_target_warnings(sextant-icp-odometry)
