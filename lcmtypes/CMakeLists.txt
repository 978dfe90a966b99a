include(SextantLcmGen)
file(GLOB SEXTANT_LCM_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS *.lcm)
sextant_lcm_cpp(sextant_lcmtypes FILES ${SEXTANT_LCM_FILES})
add_library(sextant::lcmtypes ALIAS sextant_lcmtypes)
