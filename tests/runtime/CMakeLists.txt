# Tests of daemons/runtime. runtime_echo_daemon is a test-only daemon on the runtime, used
# in-process (sextant_runtime_echo) and as a child process (exit codes, signals, lockstep).
add_library(sextant_runtime_echo STATIC echo_daemon.cpp)
target_link_libraries(sextant_runtime_echo PUBLIC sextant::daemon_runtime)
sextant_target_warnings(sextant_runtime_echo)

add_executable(runtime_echo_daemon echo_daemon_main.cpp)
target_link_libraries(runtime_echo_daemon PRIVATE sextant_runtime_echo)
sextant_target_warnings(runtime_echo_daemon)

# The README's example daemon, built and run so that the documentation stays true.
add_executable(runtime_readme_example readme_example_main.cpp)
target_link_libraries(runtime_readme_example PRIVATE sextant::daemon_runtime)
sextant_target_warnings(runtime_readme_example)

# Writes synthetic scan logs for measuring lockstep throughput (README: "Measured").
add_executable(runtime_make_scan_log make_scan_log_main.cpp)
target_link_libraries(runtime_make_scan_log PRIVATE sextant::daemon_runtime)
sextant_target_warnings(runtime_make_scan_log)

sextant_test(test_runtime_wire_guard SOURCES test_runtime_wire_guard.cpp DEPS sextant::daemon_runtime TIMEOUT 60)
foreach(t daemon lockstep process service_notify time_jumps)
  sextant_test(test_runtime_${t} SOURCES test_runtime_${t}.cpp DEPS sextant_runtime_echo TIMEOUT 120)
  target_compile_definitions(test_runtime_${t} PRIVATE
    RUNTIME_ECHO_DAEMON="$<TARGET_FILE:runtime_echo_daemon>"
    RUNTIME_README_EXAMPLE="$<TARGET_FILE:runtime_readme_example>")
  add_dependencies(test_runtime_${t} runtime_echo_daemon runtime_readme_example)
endforeach()
