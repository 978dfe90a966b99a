# sextant-odometry-calibrate: the least squares on synthetic motions, the simulator's wheel
# parameters recovered through the executable, the BreezySLAM reader (real logs when present).
sextant_test(test_odometry_calibration SOURCES test_odometry_calibration.cpp
  DEPS sextant::odometry_calibration TIMEOUT 120)
target_compile_definitions(test_odometry_calibration PRIVATE
  SEXTANT_CALIBRATE_EXE="$<TARGET_FILE:sextant-odometry-calibrate>"
  SEXTANT_SIM_EXE="$<TARGET_FILE:sextant-sim>")
add_dependencies(test_odometry_calibration sextant-odometry-calibrate sextant-sim)
