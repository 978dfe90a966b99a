sextant_test(test_icp_real_data SOURCES test_icp_real_data.cpp
  DEPS sextant::icp sextant::pointcloud_io sextant_icp_tools_common TIMEOUT 120)
