# Point-cloud file readers (PCD ascii/binary, PLY ascii, legacy VTK ascii) for tools and tests.
add_library(sextant_pointcloud_io STATIC src/read_pcd.cpp src/read_ply.cpp src/read_vtk.cpp)
target_include_directories(sextant_pointcloud_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_pointcloud_io PUBLIC Eigen3::Eigen)
sextant_target_warnings(sextant_pointcloud_io)
add_library(sextant::pointcloud_io ALIAS sextant_pointcloud_io)
