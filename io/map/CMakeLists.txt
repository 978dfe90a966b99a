# Grid-map files: ROS map_server PGM+YAML, PNG renders, cropping, atomic file replacement. Used by
# the simulator, the mapper, the localizer and the map tools. Headers <sextant/io/...>, namespace
# sextant::map_io.
sextant_io_library(map SOURCES
  src/atomic_file.cpp
  src/grid_map.cpp
  src/map_crop.cpp
  src/pgm.cpp
  src/png_render.cpp
  src/ros_map.cpp
  PRIVATE_DEPS opencv_core opencv_imgcodecs)
