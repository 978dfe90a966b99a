# Map pictures for people: a legend and a scale bar in metres drawn on a rendered map
# (OpenCV). Used by every tool that writes a map PNG.
add_library(sextant_map_picture STATIC src/map_picture.cpp)
target_include_directories(sextant_map_picture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_map_picture PUBLIC opencv_core opencv_imgproc sextant::io_map PRIVATE opencv_imgcodecs)
sextant_target_warnings(sextant_map_picture)
add_library(sextant::map_picture ALIAS sextant_map_picture)
