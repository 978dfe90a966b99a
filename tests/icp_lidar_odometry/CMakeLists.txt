sextant_test(test_icp_lidar_odometry SOURCES test_lidar_odometry.cpp
  DEPS sextant::lidar_odometry sextant_icp_tools_common sextant::allocation_counter TIMEOUT 120)
# Real data: the fused odometry on the first 1500 scans of fr079.clf against the corrected log.
sextant_test(test_icp_lidar_odometry_real_data SOURCES test_lidar_odometry_real_data.cpp
  DEPS sextant::lidar_odometry sextant::datasets sextant_icp_tools_common TIMEOUT 240)
# The eval tool's peer exchange (--scans-out, --peer-trajectory), also end to end on fr079.clf.
sextant_test(test_icp_peer_exchange SOURCES test_peer_exchange.cpp
  DEPS sextant_icp_tools_common TIMEOUT 240)
add_dependencies(test_icp_peer_exchange sextant-lidar-odometry-eval)
