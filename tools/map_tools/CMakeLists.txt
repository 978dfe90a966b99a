# Map comparison / trajectory helpers (tools layer: files allowed) and the CLI tools.
add_library(sextant_map_tools STATIC src/octree_compare.cpp src/grid_compare.cpp src/tum_trajectory.cpp)
target_include_directories(sextant_map_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_map_tools PUBLIC sextant::octomap sextant::io_map)
sextant_target_warnings(sextant_map_tools)
add_library(sextant::map_tools ALIAS sextant_map_tools)

add_executable(sextant-map-from-carmen src/map_from_carmen_main.cpp)
target_link_libraries(sextant-map-from-carmen PRIVATE sextant::io_params sextant::map_picture sextant::map_tools sextant::occupancy_grid sextant::datasets sextant::io_map)
sextant_target_warnings(sextant-map-from-carmen)

add_executable(sextant-map-render src/map_render_main.cpp)
target_link_libraries(sextant-map-render PRIVATE sextant::io_params sextant::map_tools sextant::io_map sextant::map_picture opencv_core opencv_imgproc opencv_imgcodecs)
sextant_target_warnings(sextant-map-render)

add_executable(sextant-map-compare src/map_compare_main.cpp)
target_link_libraries(sextant-map-compare PRIVATE sextant::io_params sextant::map_tools sextant::io_map)
sextant_target_warnings(sextant-map-compare)
