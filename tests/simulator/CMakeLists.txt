sextant_test(test_sim_models SOURCES test_sim_models.cpp
  DEPS sextant::simulator sextant::grid_raycast sextant::allocation_counter)
sextant_test(test_sim_log SOURCES test_sim_log.cpp DEPS sextant::simulator sextant::grid_raycast)
# test_sim_log runs the real executable.
add_dependencies(test_sim_log sextant-sim)
target_compile_definitions(test_sim_log PRIVATE SEXTANT_SIM_EXE="$<TARGET_FILE:sextant-sim>")
# Wheel encoders and gyro of the simulator, checked through the wheel-odometry core.
sextant_test(test_sim_wheel_sensors SOURCES test_sim_wheel_sensors.cpp
  DEPS sextant::simulator sextant::wheel_odometry)
