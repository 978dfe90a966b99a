# Each subfolder with a CMakeLists.txt is one component.
file(GLOB component_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT component_dirs)
foreach(dir IN LISTS component_dirs)
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
