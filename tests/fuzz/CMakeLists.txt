# Fuzz targets (tools/fuzz/README.md). Each <target>_fuzz.cpp defines LLVMFuzzerTestOneInput
# on a real parser or decoder. In a normal build each is linked with replay_main.cpp and
# registered as the ctest test fuzz_<target> (label fuzz), which runs every file of
# corpus/<target>/ and crashes/<target>/ through it (so CI replays the corpus under Release and ASan + UBSan).
# With -DSEXTANT_FUZZ=ON (clang) the same sources link libFuzzer's main instead; tools/fuzz/run
# builds and runs them.
add_library(sextant_fuzz_support STATIC fuzz_support.cpp)
sextant_target_warnings(sextant_fuzz_support)

# sextant_fuzz_target(<target> DEPS ...): executable fuzz_<target> from <target>_fuzz.cpp.
function(sextant_fuzz_target target)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  set(exe fuzz_${target})
  if(SEXTANT_FUZZ)
    add_executable(${exe} ${target}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set(replay_args -runs=0)
  else()
    add_executable(${exe} ${target}_fuzz.cpp replay_main.cpp)
    set(replay_args)
  endif()
  target_link_libraries(${exe} PRIVATE sextant_fuzz_support ${ARG_DEPS})
  sextant_target_warnings(${exe})
  # crashes/<target>: inputs that once crashed or failed a check, kept by name (never merged away).
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
  endif()
  add_test(NAME fuzz_${target} COMMAND ${exe} ${replay_args} ${dirs})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 300)
  set_property(GLOBAL APPEND PROPERTY SEXTANT_FUZZ_TARGETS ${exe})
endfunction()

sextant_fuzz_target(lcm_messages DEPS sextant::daemon_runtime)
sextant_fuzz_target(lcm_log DEPS sextant::io_lcm_log)
sextant_fuzz_target(carmen DEPS sextant::datasets)
sextant_fuzz_target(ros_map DEPS sextant::io_map)
sextant_fuzz_target(octomap DEPS sextant::mapper_daemon_lib sextant::octomap)
sextant_fuzz_target(color_model DEPS sextant::io_color_model)
sextant_fuzz_target(point_cloud DEPS sextant::pointcloud_io)
sextant_fuzz_target(config DEPS sextant::io_params)

# `cmake --build B --target fuzz_all` builds every target (what tools/fuzz/run does).
get_property(_sextant_fuzz_exes GLOBAL PROPERTY SEXTANT_FUZZ_TARGETS)
add_custom_target(fuzz_all DEPENDS ${_sextant_fuzz_exes})

# The seed generator: small valid inputs written by the project's own encoders and writers
# (tools/fuzz/README.md). Not a test; run by hand when a format changes.
if(NOT SEXTANT_FUZZ)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE sextant::lcmtypes sextant::io_map sextant::io_color_model
                        sextant::mapper_daemon_lib sextant::octomap PkgConfig::LCM opencv_core opencv_imgcodecs)
  sextant_target_warnings(fuzz_make_seeds)
endif()
