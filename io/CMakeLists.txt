# io/: file formats, LCM-free, used by daemons and tools (which never include each other).
# Checked below for every target made by sextant_io_library(): none may link LCM.
set(SEXTANT_IO_TARGETS "" CACHE INTERNAL "")

# sextant_io_library(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...]) -> target sextant_io_<name>, alias
# sextant::io_<name>, public headers under <name>/include (included as <sextant/io/...>).
function(sextant_io_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(sextant_io_${name} STATIC ${ARG_SOURCES})
  target_include_directories(sextant_io_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(sextant_io_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  sextant_target_warnings(sextant_io_${name})
  add_library(sextant::io_${name} ALIAS sextant_io_${name})
  set(SEXTANT_IO_TARGETS "${SEXTANT_IO_TARGETS};sextant_io_${name}" CACHE INTERNAL "")
endfunction()

sextant_add_components(
  lcm_log map color_model params)

# The layering rule: an io target must not see LCM (it reads and writes files only).
foreach(t IN LISTS SEXTANT_IO_TARGETS)
  if(t)
    get_target_property(libs ${t} LINK_LIBRARIES)
    # PkgConfig::LCM or a plain -llcm; not io targets whose names merely contain "lcm".
    if(libs MATCHES "PkgConfig::LCM|(^|;)(-l)?lcm(;|$)|liblcm")
      message(FATAL_ERROR "io target ${t} links LCM (${libs}); io/ must stay middleware-free")
    endif()
  endif()
endforeach()
