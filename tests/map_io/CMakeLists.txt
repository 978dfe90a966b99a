sextant_test(test_map_io SOURCES test_map_io.cpp DEPS sextant::map_io opencv_core opencv_imgcodecs)
