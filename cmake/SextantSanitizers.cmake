# -DSEXTANT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
option(SEXTANT_SANITIZE "Build with ASan + UBSan" OFF)
if(SEXTANT_SANITIZE)
  # -g1 (line tables only) overrides the build type's -g: enough for sanitizer stack traces, and
  # less debug info to generate for Eigen-heavy code on CI's two cores.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(SEXTANT_SANITIZE=1)
endif()
