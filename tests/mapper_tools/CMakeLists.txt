sextant_test(test_mapper_tools
  SOURCES test_map_tools.cpp
  DEPS sextant::map_tools sextant::io_map sextant::octomap opencv_core opencv_imgcodecs
  TIMEOUT 120)
add_dependencies(test_mapper_tools sextant-map-from-carmen sextant-map-render sextant-map-compare)
