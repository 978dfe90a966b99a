sextant_test(test_map_io SOURCES test_map_io.cpp DEPS sextant::io_map opencv_core opencv_imgcodecs)
