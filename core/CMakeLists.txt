# core/: pure estimation libraries (Eigen, std; OpenCV/OctoMap only where a core needs them).
# Never LCM, files or logging: checked below for every target made by sextant_core_library().
set(SEXTANT_CORE_TARGETS "" CACHE INTERNAL "")

# sextant_core_library(<name> SOURCES ... [DEPS ...]) -> target sextant_<name>, alias sextant::<name>,
# public headers under <name>/include (included as <sextant/<name>/...>).
function(sextant_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(sextant_${name} STATIC ${ARG_SOURCES})
    target_include_directories(sextant_${name} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(sextant_${name} PUBLIC Eigen3::Eigen ${ARG_DEPS})
    sextant_target_warnings(sextant_${name})
  else()
    add_library(sextant_${name} INTERFACE)
    target_include_directories(sextant_${name} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(sextant_${name} INTERFACE Eigen3::Eigen ${ARG_DEPS})
  endif()
  add_library(sextant::${name} ALIAS sextant_${name})
  # Installed as Sextant::<name> (cmake/SextantInstall.cmake), headers as <sextant/<name>/...>.
  set_target_properties(sextant_${name} PROPERTIES EXPORT_NAME ${name})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
  set(SEXTANT_CORE_TARGETS "${SEXTANT_CORE_TARGETS};sextant_${name}" CACHE INTERNAL "")
endfunction()

sextant_add_components(
  allocation_counter worker_pool gaussian gmm ball_detector kalman grid_raycast occupancy_grid
  octree_mapping particle_filter icp lidar_odometry wheel_odometry)

# The layering rule: a core target must not see LCM.
foreach(t IN LISTS SEXTANT_CORE_TARGETS)
  if(t)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(libs ${t} INTERFACE_LINK_LIBRARIES)
    else()
      get_target_property(libs ${t} LINK_LIBRARIES)
    endif()
    if(libs MATCHES "LCM|lcm")
      message(FATAL_ERROR "core target ${t} links LCM (${libs}); core/ must stay middleware-free")
    endif()
  endif()
endforeach()
