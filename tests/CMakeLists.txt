include(GoogleTest)

# sextant_test(<name> SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s])
# One GoogleTest executable; every TEST is registered with ctest. Tests get the data
# directory through SEXTANT_SHARED_DATA_DIR and a scratch directory under the build tree.
function(sextant_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sextant_test_main ${ARG_DEPS})
  sextant_target_pch(${name} TEST)
  target_compile_definitions(${name} PRIVATE
    SEXTANT_SHARED_DATA_DIR="${SEXTANT_SHARED_DATA_DIR}"
    SEXTANT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SEXTANT_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output/${name}"
    SEXTANT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  sextant_target_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# sextant_benchmark(<name> SOURCES ... DEPS ...): a Google Benchmark executable (not a test).
function(sextant_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT SEXTANT_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE SEXTANT_SHARED_DATA_DIR="${SEXTANT_SHARED_DATA_DIR}")
  sextant_target_warnings(${name})
endfunction()

if(SEXTANT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The main() of every sextant_test(): GoogleTest's, plus the rule that with CI=true in the
# environment a test skipped for a missing file of SEXTANT_SHARED_DATA_DIR fails (common/).
add_library(sextant_test_main STATIC common/test_main.cpp)
target_link_libraries(sextant_test_main PUBLIC GTest::gtest)
target_compile_definitions(sextant_test_main PRIVATE
  SEXTANT_SHARED_DATA_DIR="${SEXTANT_SHARED_DATA_DIR}")
sextant_target_warnings(sextant_test_main)

sextant_add_components(
  allocation_counter bench bindings daemon_startup datasets fault_campaign fuzz grid_raycast
  icp_core icp_daemon icp_lidar_odometry icp_pointcloud_io icp_real_data install io_lcm_log launch
  layers localizer_core localizer_daemon localizer_eval logplayer map_io map_picture mapper_daemon
  mapper_daemon3d mapper_grid mapper_lidar3d mapper_octomap mapper_octree mapper_tools monitor
  odometry_calibration odometry_daemon params pointcloud_log runtime simulator test_main tracker_daemon
  tracker_detector tracker_gaussian tracker_gmm tracker_kalman tracker_tools wheel_odometry)
