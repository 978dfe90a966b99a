# Lidar odometry: scan-to-local-map ICP with an adaptive threshold (KISS-ICP style), 2D and 3D.
sextant_core_library(lidar_odometry SOURCES src/lidar_odometry_config.cpp src/lidar_odometry.cpp DEPS sextant::icp)
