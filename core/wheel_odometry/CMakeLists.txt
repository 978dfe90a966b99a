# Wheel-encoder odometry: differential-drive arc integration, per-wheel noise model, optional
# gyro heading fusion, plausibility gate on ticks and gyro samples.
sextant_core_library(wheel_odometry SOURCES src/wheel_odometry_config.cpp src/wheel_odometry.cpp)
