cmake_minimum_required(VERSION 3.22)
project(sextant VERSION 0.1.0 LANGUAGES C CXX)

# Release unless the caller chose otherwise (multi-config generators choose per build).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SextantWarnings)
include(SextantPch)
include(SextantSanitizers)
include(SextantFuzz)
include(SextantComponents)
include(SextantInstall)
include(SextantLayers)
include(SextantLcmGen)

option(SEXTANT_CORE_ONLY
  "Build and install only the core libraries (core/): needs Eigen and OctoMap alone, no LCM, OpenCV or tests" OFF)
option(SEXTANT_BUILD_BENCHMARKS "Build Google Benchmarks under tests/bench" ON)
option(SEXTANT_WITH_PCL "Build the PCL peer benchmarks (needs libpcl-dev)" OFF)
option(SEXTANT_WITH_MRPT
  "Build the MRPT localization peer: bench_localizer and sextant-localize-eval --peer (needs libmrpt-slam-dev)" OFF)
include(CTest)

# Where tests and benchmarks find ../shared/data (absent data => tests skip with a message).
set(SEXTANT_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding the shared datasets (MANIFEST.md)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(Threads REQUIRED)

# OctoMap 1.9's config exports variables, not targets: wrap them once.
if(NOT TARGET sextant_octomap)
  add_library(sextant_octomap INTERFACE)
  target_include_directories(sextant_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(sextant_octomap INTERFACE ${OCTOMAP_LIBRARIES})
  add_library(sextant::octomap ALIAS sextant_octomap)
  set_target_properties(sextant_octomap PROPERTIES EXPORT_NAME octomap)
endif()

if(SEXTANT_CORE_ONLY)
  add_subdirectory(core)
  sextant_install_cores()
  sextant_check_layers()
  return()
endif()

include(SextantBindings)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ml video)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)  # sd_notify for systemd units
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
add_subdirectory(lcmtypes)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(daemons)
add_subdirectory(tools)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

sextant_install()
sextant_check_layers()
