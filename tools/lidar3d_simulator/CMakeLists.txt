# 3D lidar simulator inside an OctoMap world: library (used by tests and benchmarks) + CLI.
add_library(sextant_lidar3d_simulator STATIC src/lidar3d_simulator.cpp)
target_include_directories(sextant_lidar3d_simulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_lidar3d_simulator PUBLIC Eigen3::Eigen sextant::octomap)
sextant_target_warnings(sextant_lidar3d_simulator)
add_library(sextant::lidar3d_simulator ALIAS sextant_lidar3d_simulator)

add_executable(sextant-lidar3d-sim src/main.cpp)
target_link_libraries(sextant-lidar3d-sim PRIVATE sextant::lidar3d_simulator sextant::io_params sextant::lcmtypes PkgConfig::LCM)
sextant_target_warnings(sextant-lidar3d-sim)
