# sextant-monitor: a terminal view of every daemon's status on the bus (README.md).
# StatusBoard holds no LCM (the caller feeds payloads), so tests drive it directly.
add_library(sextant_monitor_lib STATIC src/status_board.cpp)
target_include_directories(sextant_monitor_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_monitor_lib PUBLIC sextant::lcmtypes)
sextant_target_warnings(sextant_monitor_lib)
add_library(sextant::monitor ALIAS sextant_monitor_lib)

add_executable(sextant-monitor src/monitor_main.cpp)
target_link_libraries(sextant-monitor PRIVATE sextant::monitor sextant::io_params PkgConfig::LCM)
sextant_target_warnings(sextant-monitor)
