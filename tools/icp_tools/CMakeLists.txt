# Command-line ICP tools: sextant-register (two clouds), sextant-lidar-odometry-eval (CARMEN logs)
# and sextant-lidar3d-odometry-eval (simulated 3D sweeps in an OctoMap world).
add_library(sextant_icp_tools_common STATIC src/transform_file.cpp src/segment_errors.cpp src/motion_nees.cpp
  src/peer_exchange.cpp)
target_include_directories(sextant_icp_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sextant_icp_tools_common PUBLIC Eigen3::Eigen)
sextant_target_warnings(sextant_icp_tools_common)

add_executable(sextant-register src/register_main.cpp)
target_link_libraries(sextant-register PRIVATE
  sextant::icp sextant::pointcloud_io sextant::io_params sextant_icp_tools_common)
sextant_target_warnings(sextant-register)

add_executable(sextant-lidar-odometry-eval src/lidar_odometry_eval_main.cpp)
target_link_libraries(sextant-lidar-odometry-eval PRIVATE
  sextant::lidar_odometry sextant::datasets sextant::io_params sextant_icp_tools_common)
sextant_target_warnings(sextant-lidar-odometry-eval)

add_executable(sextant-lidar3d-odometry-eval src/lidar3d_odometry_eval_main.cpp)
target_link_libraries(sextant-lidar3d-odometry-eval PRIVATE
  sextant::lidar_odometry sextant::lidar3d_simulator sextant::io_params sextant_icp_tools_common)
sextant_target_warnings(sextant-lidar3d-odometry-eval)
