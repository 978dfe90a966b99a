# localizer daemon: LCM <-> sextant::particle_filter; maps from sextant::io_map files or
# MAP_GRID tiles. The library holds everything but main() so the tests can use the pieces.
add_library(sextant_localizer_daemon_lib STATIC
  src/localizer_config.cpp
  src/message_conversion.cpp
  src/tile_assembler.cpp
  src/odometry_gate.cpp)
target_include_directories(sextant_localizer_daemon_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_localizer_daemon_lib
  PUBLIC sextant::particle_filter sextant::daemon_runtime sextant::lcmtypes
  PRIVATE ZLIB::ZLIB)
sextant_target_warnings(sextant_localizer_daemon_lib)
add_library(sextant::localizer_daemon_lib ALIAS sextant_localizer_daemon_lib)

add_executable(sextant-localizer src/main.cpp)
target_link_libraries(sextant-localizer PRIVATE sextant::localizer_daemon_lib sextant::io_map)
sextant_target_warnings(sextant-localizer)
