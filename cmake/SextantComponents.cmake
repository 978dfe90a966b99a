# sextant_add_component_dirs(): add every subfolder of the current source folder that has a
# CMakeLists.txt, in sorted order, so a new component needs no edit outside its own folder.
# A macro, not a function: the subfolders then see the caller's variables, as a plain
# add_subdirectory() would.
macro(sextant_add_component_dirs)
  file(GLOB _sextant_component_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _sextant_component_dirs)
  foreach(_sextant_dir IN LISTS _sextant_component_dirs)
    if(EXISTS ${_sextant_dir}/CMakeLists.txt)
      add_subdirectory(${_sextant_dir})
    endif()
  endforeach()
endmacro()
