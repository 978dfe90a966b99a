# mapper daemon: LCM <-> sextant::occupancy_grid (2D) and sextant::octree_mapping (3D),
# snapshots through sextant::io_map.
add_library(sextant_mapper_daemon_lib STATIC
  src/pose_buffer.cpp src/pose_buffer3.cpp src/grid_snapshot.cpp src/grid_tiles.cpp
  src/octree_snapshot.cpp src/verified_snapshot.cpp)
target_include_directories(sextant_mapper_daemon_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_mapper_daemon_lib PUBLIC
  sextant::occupancy_grid sextant::octree_mapping sextant::io_map sextant::lcmtypes ZLIB::ZLIB)
sextant_target_warnings(sextant_mapper_daemon_lib)
add_library(sextant::mapper_daemon_lib ALIAS sextant_mapper_daemon_lib)

add_executable(sextant-mapper src/main.cpp)
target_link_libraries(sextant-mapper PRIVATE sextant::mapper_daemon_lib sextant::daemon_runtime)
sextant_target_warnings(sextant-mapper)
