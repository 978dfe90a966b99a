# odometry daemon (sextant-odometry): lockstep replays of synthetic tick/IMU logs with hostile
# samples, against the analytic arc and the core driven directly; configuration errors.
sextant_test(test_odometry_daemon SOURCES test_odometry_daemon.cpp
  DEPS sextant::odometry_daemon_lib sextant::lcmtypes PkgConfig::LCM TIMEOUT 120)
target_compile_definitions(test_odometry_daemon PRIVATE
  SEXTANT_ODOMETRY_DAEMON="$<TARGET_FILE:sextant-odometry>"
  SEXTANT_SIM_EXE="$<TARGET_FILE:sextant-sim>")
add_dependencies(test_odometry_daemon sextant-odometry sextant-sim)
