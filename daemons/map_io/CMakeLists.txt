# sextant::map_io: grid-map files (ROS map_server PGM+YAML, PNG renders) for the simulator,
# mapper and localizer. File I/O, so it lives beside the daemons, not in core/.
add_library(sextant_map_io STATIC
  src/atomic_file.cpp
  src/grid_map.cpp
  src/map_crop.cpp
  src/pgm.cpp
  src/png_render.cpp
  src/ros_map.cpp)
target_include_directories(sextant_map_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_map_io PRIVATE opencv_core opencv_imgcodecs)
sextant_target_warnings(sextant_map_io)
add_library(sextant::map_io ALIAS sextant_map_io)
