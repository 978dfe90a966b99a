# sextant-pointcloud-log: a folder of PCD/PLY/VTK clouds -> LCM event log (point_cloud_t, pose3d_t).
add_library(sextant_pointcloud_log STATIC src/cloud_sequence.cpp)
target_include_directories(sextant_pointcloud_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_pointcloud_log PUBLIC Eigen3::Eigen)
sextant_target_warnings(sextant_pointcloud_log)
add_library(sextant::pointcloud_log ALIAS sextant_pointcloud_log)

add_executable(sextant-pointcloud-log src/main.cpp)
target_link_libraries(sextant-pointcloud-log PRIVATE sextant::pointcloud_log sextant::io_params sextant::pointcloud_io sextant::lcmtypes PkgConfig::LCM)
sextant_target_warnings(sextant-pointcloud-log)
