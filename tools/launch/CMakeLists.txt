# sextant-launch: a small supervisor for a stack of daemons where systemd is not running
# (README.md). Process control only: no LCM, no daemon headers.
add_library(sextant_launch_lib STATIC src/stack_file.cpp)
target_include_directories(sextant_launch_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
sextant_target_warnings(sextant_launch_lib)
add_library(sextant::launch ALIAS sextant_launch_lib)

add_executable(sextant-launch src/launch_main.cpp)
target_link_libraries(sextant-launch PRIVATE sextant::launch sextant::io_params)
sextant_target_warnings(sextant-launch)
