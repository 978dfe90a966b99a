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

# sextant_lcm_wire_tables(<target>)
# Generates the runtime's wire layouts and array-size fitting from the .lcm files given to
# sextant_lcm_cpp (cmake/lcm_wire_tables.cmake), adds the generated source to <target> and
# the folder holding sextant/runtime/*.inc to its public include path. Adding a message
# therefore touches only lcmtypes/.
function(sextant_lcm_wire_tables target)
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(inc_dir ${out_dir}/sextant/runtime)
  set(outputs ${inc_dir}/wire_layouts.inc ${inc_dir}/array_sizes.inc ${inc_dir}/lcm_types.inc
              ${out_dir}/array_sizes_generated.cpp)
  list(JOIN SEXTANT_LCM_FILES_ABS "|" files)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${inc_dir}
    COMMAND ${CMAKE_COMMAND} "-DLCM_FILES=${files}" -DOUT_LAYOUTS=${inc_dir}/wire_layouts.inc
            -DOUT_SIZES_H=${inc_dir}/array_sizes.inc -DOUT_FWD=${inc_dir}/lcm_types.inc
            -DOUT_SIZES_CC=${out_dir}/array_sizes_generated.cpp
            -P ${PROJECT_SOURCE_DIR}/cmake/lcm_wire_tables.cmake
    DEPENDS ${SEXTANT_LCM_FILES_ABS} ${PROJECT_SOURCE_DIR}/cmake/lcm_wire_tables.cmake
    COMMENT "wire layouts and array sizes from lcmtypes/*.lcm"
    VERBATIM)
  add_custom_target(${target}_wire_tables DEPENDS ${outputs})
  add_dependencies(${target} ${target}_wire_tables)
  target_sources(${target} PRIVATE ${out_dir}/array_sizes_generated.cpp)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${out_dir}>)
endfunction()

# sextant_lcm_dump_tables(<target>)
# Generates, from the same .lcm files, <gen>/sextant/lcm_headers.inc (every message header and
# the SEXTANT_LCM_TYPES(X) list) and <gen>/sextant/lcm_json_fields.inc (one fields(Json&, const
# T&) writer per type, in .lcm order) for <target>'s sources (sextant-lcmlog-dump).
function(sextant_lcm_dump_tables target)
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(outputs ${out_dir}/sextant/lcm_headers.inc ${out_dir}/sextant/lcm_json_fields.inc)
  list(JOIN SEXTANT_LCM_FILES_ABS "|" files)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}/sextant
    COMMAND ${CMAKE_COMMAND} "-DLCM_FILES=${files}" -DOUT_HEADERS=${out_dir}/sextant/lcm_headers.inc
            -DOUT_JSON=${out_dir}/sextant/lcm_json_fields.inc
            -P ${PROJECT_SOURCE_DIR}/cmake/lcm_wire_tables.cmake
    DEPENDS ${SEXTANT_LCM_FILES_ABS} ${PROJECT_SOURCE_DIR}/cmake/lcm_wire_tables.cmake
    COMMENT "message headers and JSON field writers from lcmtypes/*.lcm"
    VERBATIM)
  add_custom_target(${target}_lcm_tables DEPENDS ${outputs})
  add_dependencies(${target} ${target}_lcm_tables)
  target_include_directories(${target} PRIVATE ${out_dir})
endfunction()
