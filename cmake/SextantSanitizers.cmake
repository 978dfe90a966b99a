# -DSEXTANT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
option(SEXTANT_SANITIZE "Build with ASan + UBSan" OFF)
if(SEXTANT_SANITIZE)
  # -O1 -g1 override the build type's -O2 -g: line tables are enough for sanitizer stack traces,
  # and -O1 compiles the Eigen-heavy code about 20% faster on CI's two cores (measured on
  # a session-1 test_kalman_filter.cpp: 313 s -> 253 s) while keeping the tests' run time reasonable.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(SEXTANT_SANITIZE=1)
endif()
