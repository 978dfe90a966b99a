# -DSEXTANT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
option(SEXTANT_SANITIZE "Build with ASan + UBSan" OFF)
if(SEXTANT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(SEXTANT_SANITIZE=1)
endif()
