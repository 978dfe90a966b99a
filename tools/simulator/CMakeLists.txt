# sextant-sim: simulated robot (odometry + 2D lidar in a floor plan) -> LCM event log with ground truth.
# sextant_simulator holds everything but main(), so tests drive the same code in-process.
add_library(sextant_simulator STATIC
  src/floor_plan.cpp
  src/lcm_log_sink.cpp
  src/lidar_model.cpp
  src/odometry_noise.cpp
  src/sim_cli.cpp
  src/simulation.cpp
  src/tum_trajectory.cpp
  src/unicycle_driver.cpp
  src/waypoint_file.cpp
  src/wheel_sensors.cpp)
target_include_directories(sextant_simulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_simulator PUBLIC sextant::io_map sextant::grid_raycast sextant::lcmtypes Eigen3::Eigen)
sextant_target_warnings(sextant_simulator)
add_library(sextant::simulator ALIAS sextant_simulator)

add_executable(sextant-sim src/main.cpp)
target_link_libraries(sextant-sim PRIVATE sextant::simulator sextant::map_picture)
sextant_target_warnings(sextant-sim)
