# sextant::datasets: readers for recorded datasets (CARMEN logs plain/.gz/.bz2, image folders).
# A tools-layer library: files yes, LCM no (the player converts records to messages).
add_library(sextant_datasets STATIC
  src/read_policy.cpp
  src/decimal_time.cpp
  src/line_source.cpp
  src/carmen_reader.cpp
  src/image_folder.cpp
  src/scan_matching.cpp
  src/stamp_repair.cpp)
target_include_directories(sextant_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_datasets PRIVATE ZLIB::ZLIB BZip2::BZip2)
sextant_target_warnings(sextant_datasets)
add_library(sextant::datasets ALIAS sextant_datasets)
