# The CI rule of tests/common/test_main.cpp: a probe built on it, run with and without CI=true.
add_executable(test_main_probe probe_main.cpp)
target_link_libraries(test_main_probe PRIVATE sextant_test_main)
target_compile_definitions(test_main_probe PRIVATE
  SEXTANT_SHARED_DATA_DIR="${SEXTANT_SHARED_DATA_DIR}")
sextant_target_warnings(test_main_probe)

sextant_test(test_test_main SOURCES test_test_main.cpp TIMEOUT 60)
target_compile_definitions(test_test_main PRIVATE PROBE_EXE="$<TARGET_FILE:test_main_probe>")
add_dependencies(test_test_main test_main_probe)
