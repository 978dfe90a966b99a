# sextant_lcm_cpp(<target> FILES a.lcm b.lcm ...)
# Runs lcm-gen --cpp at build time into the build tree; <target> is an INTERFACE library that
# carries the include directory (<build>/lcmtypes/gen, headers as <sextant/xxx_t.hpp>).
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
function(sextant_lcm_cpp target)
  cmake_parse_arguments(ARG "" "" "FILES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(headers)
  foreach(f IN LISTS ARG_FILES)
    get_filename_component(name ${f} NAME_WE)
    list(APPEND headers ${out_dir}/sextant/${name}.hpp)
  endforeach()
  set(abs_files)
  foreach(f IN LISTS ARG_FILES)
    list(APPEND abs_files ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endforeach()
  add_custom_command(
    OUTPUT ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
    COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std=c++11 --cpp-hpath ${out_dir} ${abs_files}
    DEPENDS ${abs_files}
    COMMENT "lcm-gen: C++ headers for ${target}"
    VERBATIM)
  add_custom_target(${target}_gen DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} SYSTEM INTERFACE
    $<BUILD_INTERFACE:${out_dir}> $<INSTALL_INTERFACE:include>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME lcmtypes)
  # For the install rules: the .lcm files and the folder holding sextant/xxx_t.hpp.
  set(SEXTANT_LCM_FILES_ABS ${abs_files} CACHE INTERNAL "")
  set(SEXTANT_LCM_GEN_DIR ${out_dir} CACHE INTERNAL "")
  target_link_libraries(${target} INTERFACE PkgConfig::LCM)
endfunction()
