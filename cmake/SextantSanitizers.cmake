# -DSEXTANT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
option(SEXTANT_SANITIZE "Build with ASan + UBSan" OFF)
if(SEXTANT_SANITIZE)
  # -O1 -g1 override the build type's -O2 -g: line tables are enough for sanitizer stack traces,
  # and -O1 compiles the Eigen-heavy code about 20% faster on CI's two cores (measured on
  # test_kalman_filter.cpp: 313 s -> 253 s) while keeping the tests' run time reasonable.
  # UBSan's alignment, null and object-size checks are left out: they more than double the
  # compile time of the Eigen-heavy files (tests/icp_core/test_kd_tree.cpp: 17 s with ASan alone,
  # 43 s with all of UBSan, 20 s without those three), which kept CI above its time budget.
  # ASan already reports what null and object-size would (a dereferenced null pointer, an
  # out-of-bounds access), and on x86-64 a misaligned scalar access does not fault; the other
  # UBSan checks (signed overflow, shifts, bounds, bool/enum loads, pointer overflow, vptr,
  # division by zero, unreachable, return) stay on.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null,object-size
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(SEXTANT_SANITIZE=1)
endif()
