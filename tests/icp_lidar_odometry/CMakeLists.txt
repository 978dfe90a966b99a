sextant_test(test_icp_lidar_odometry SOURCES test_lidar_odometry.cpp
  DEPS sextant::lidar_odometry sextant_icp_tools_common sextant::allocation_counter TIMEOUT 120)
