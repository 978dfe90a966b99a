# sextant_add_components(<name>...): add the listed subfolders of the current source folder, in
# that order. Each layer's CMakeLists.txt lists its components, so it names the architecture; a
# subfolder that has a CMakeLists.txt but is not listed stops the configure step (a component
# silently left out of the build would otherwise go unnoticed).
# A macro, not a function: the subfolders then see the caller's variables, as a plain
# add_subdirectory() would.
macro(sextant_add_components)
  set(_sextant_listed ${ARGN})
  foreach(_sextant_component IN LISTS _sextant_listed)
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_sextant_component}/CMakeLists.txt)
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt lists component "
                          "'${_sextant_component}', which has no CMakeLists.txt")
    endif()
    add_subdirectory(${_sextant_component})
  endforeach()
  file(GLOB _sextant_component_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
  foreach(_sextant_file IN LISTS _sextant_component_files)
    get_filename_component(_sextant_component ${_sextant_file} DIRECTORY)
    if(NOT _sextant_component IN_LIST _sextant_listed)
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/${_sextant_component} has a CMakeLists.txt "
                          "but is not listed in ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt")
    endif()
  endforeach()
endmacro()
