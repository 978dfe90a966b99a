# The log player, the converter and the replay-timing probe (tools layer: LCM allowed).
add_library(sextant_logplayer_lib STATIC
  src/carmen_to_lcm.cpp
  src/event_source.cpp
  src/replay_clock.cpp
  src/player_options.cpp
  src/terminal_keys.cpp
  src/player.cpp
  src/player_command.cpp)
target_include_directories(sextant_logplayer_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_logplayer_lib
  PUBLIC sextant::datasets sextant::lcmtypes PkgConfig::LCM sextant::io_lcm_log
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
sextant_target_warnings(sextant_logplayer_lib)
add_library(sextant::logplayer ALIAS sextant_logplayer_lib)

add_executable(sextant-logplayer src/logplayer_main.cpp)
target_link_libraries(sextant-logplayer PRIVATE sextant::logplayer)
sextant_target_warnings(sextant-logplayer)

add_executable(sextant-log-convert src/log_convert_main.cpp)
target_link_libraries(sextant-log-convert PRIVATE sextant::logplayer)
sextant_target_warnings(sextant-log-convert)

add_executable(sextant-replay-timing src/replay_timing_main.cpp)
target_link_libraries(sextant-replay-timing PRIVATE sextant::logplayer sextant::io_params)
sextant_target_warnings(sextant-replay-timing)

add_executable(sextant-lcmlog-diff src/lcmlog_diff_main.cpp)
target_link_libraries(sextant-lcmlog-diff PRIVATE sextant::io_lcm_log sextant::io_params)
sextant_target_warnings(sextant-lcmlog-diff)
