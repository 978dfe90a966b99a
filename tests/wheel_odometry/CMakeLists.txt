sextant_test(test_wheel_odometry SOURCES test_wheel_odometry.cpp
  DEPS sextant::wheel_odometry sextant::allocation_counter TIMEOUT 60)
