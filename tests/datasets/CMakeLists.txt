sextant_test(test_datasets
  SOURCES test_carmen_radish.cpp test_carmen_malformed.cpp test_image_folder.cpp test_carmen_allocations.cpp
          test_line_source.cpp
  DEPS sextant::datasets sextant::allocation_counter ZLIB::ZLIB BZip2::BZip2
  TIMEOUT 120)

sextant_test(test_datasets_no_return
  SOURCES test_carmen_no_return.cpp
  DEPS sextant::datasets sextant::trajectory_eval sextant::map_tools ZLIB::ZLIB
  TIMEOUT 120)
