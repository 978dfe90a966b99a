sextant_test(test_icp_pointcloud_io SOURCES test_pointcloud_io.cpp DEPS sextant::pointcloud_io TIMEOUT 60)
