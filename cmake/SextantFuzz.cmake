# -DSEXTANT_FUZZ=ON (clang only): every target is compiled with libFuzzer's coverage
# instrumentation plus ASan + UBSan, and the targets of tests/fuzz link libFuzzer's main
# (-fsanitize=fuzzer) instead of the corpus replay main. tools/fuzz/run configures such a
# tree; a normal build (gcc or clang, any build type) replays the committed corpus instead.
# The UBSan checks are those of SEXTANT_SANITIZE (cmake/SextantSanitizers.cmake says why
# alignment, null and object-size are left out).
option(SEXTANT_FUZZ "Build the fuzz targets of tests/fuzz with libFuzzer (clang only)" OFF)
if(SEXTANT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SEXTANT_FUZZ=ON needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14 "
                        "-DCMAKE_C_COMPILER=clang-14); tools/fuzz/run configures it")
  endif()
  if(SEXTANT_SANITIZE)
    message(FATAL_ERROR "SEXTANT_FUZZ=ON already builds with ASan + UBSan; drop SEXTANT_SANITIZE")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize=alignment,null,object-size -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(SEXTANT_SANITIZE=1 SEXTANT_FUZZ=1)
endif()
