# Installation, the CMake package and the Debian package.
#
#   cmake --install build --prefix P    P/bin/sextant-*                       every daemon and tool
#                                       P/include/sextant/...                 core headers, generated
#                                                                             lcmtypes headers
#                                       P/lib/libsextant_*.a                  core libraries
#                                       P/lib/cmake/Sextant/                  find_package(Sextant)
#                                       P/share/sextant/lcmtypes/*.lcm        message definitions
#                                       P/etc/sextant/<daemon>.conf           example configs
#                                       P/lib/systemd/system/sextant-*        units, sextant.target
#   cpack -G DEB (in the build folder)  sextant_<version>_<arch>.deb, prefix /usr, configs in
#                                       /etc/sextant (conffiles), dependencies from dpkg-shlibdeps
#
# Executables are found by name: every executable target called sextant-* outside tests/ is
# installed, so a new daemon or tool needs no edit here.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SEXTANT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Sextant)

# The daemons that get an example config and a systemd unit (executable sextant-<name>).
set(SEXTANT_SERVICE_DAEMONS mapper localizer icp-odometry tracker odometry)

# Every executable target named sextant-* below `dir`, except under tests/.
function(_sextant_collect_programs dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  set(found ${${out}})
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE" AND t MATCHES "^sextant-")
      list(APPEND found ${t})
    endif()
  endforeach()
  foreach(d IN LISTS subdirs)
    if(NOT d MATCHES "/tests(/|$)")
      _sextant_collect_programs(${d} found)
    endif()
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

# The core libraries (sextant_core_library), the OctoMap wrapper they may link and, unless
# SEXTANT_CORE_ONLY, the lcmtypes headers target, exported as Sextant::<name>; the CMake package.
function(sextant_install_cores)
  set(libs "")
  foreach(t IN LISTS SEXTANT_CORE_TARGETS)
    if(t)
      list(APPEND libs ${t})
    endif()
  endforeach()
  list(APPEND libs sextant_octomap)
  if(TARGET sextant_lcmtypes)
    list(APPEND libs sextant_lcmtypes)
  endif()
  install(TARGETS ${libs} EXPORT SextantTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT SextantTargets NAMESPACE Sextant:: DESTINATION ${SEXTANT_INSTALL_CMAKEDIR})
  configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/packaging/SextantConfig.cmake.in
    ${CMAKE_BINARY_DIR}/SextantConfig.cmake INSTALL_DESTINATION ${SEXTANT_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/SextantConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/SextantConfig.cmake ${CMAKE_BINARY_DIR}/SextantConfigVersion.cmake
          DESTINATION ${SEXTANT_INSTALL_CMAKEDIR})
endfunction()

# Called once at the end of the top-level CMakeLists.txt, when every target exists.
function(sextant_install)
  set(programs "")
  _sextant_collect_programs(${CMAKE_SOURCE_DIR} programs)
  install(TARGETS ${programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  sextant_install_cores()

  # Message definitions and the generated C++ headers (<sextant/xxx_t.hpp>).
  install(FILES ${SEXTANT_LCM_FILES_ABS} DESTINATION ${CMAKE_INSTALL_DATADIR}/sextant/lcmtypes)
  install(DIRECTORY ${SEXTANT_LCM_GEN_DIR}/sextant DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

  # Example configs, each daemon's own --print-config so they always hold its defaults; then
  # at install time the configs and one systemd unit per daemon plus sextant.target.
  set(confs "")
  foreach(d IN LISTS SEXTANT_SERVICE_DAEMONS)
    set(exe sextant-${d})
    if(NOT TARGET ${exe})
      message(FATAL_ERROR "SEXTANT_SERVICE_DAEMONS names ${d} but there is no target ${exe}")
    endif()
    set(conf ${CMAKE_BINARY_DIR}/etc/sextant/${d}.conf)
    add_custom_command(OUTPUT ${conf}
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${exe}> -DOUT=${conf} -DDAEMON=${d}
              -P ${CMAKE_SOURCE_DIR}/cmake/packaging/print_config.cmake
      DEPENDS ${exe} ${CMAKE_SOURCE_DIR}/cmake/packaging/print_config.cmake
      COMMENT "example config etc/sextant/${d}.conf")
    list(APPEND confs ${conf})
  endforeach()
  add_custom_target(sextant_example_configs ALL DEPENDS ${confs})
  install(CODE "
    set(SEXTANT_CONFS \"${confs}\")
    set(SEXTANT_DAEMONS \"${SEXTANT_SERVICE_DAEMONS}\")
    set(SEXTANT_SOURCE_DIR \"${CMAKE_SOURCE_DIR}\")
    set(SEXTANT_BINARY_DIR \"${CMAKE_BINARY_DIR}\")
    include(\"${CMAKE_SOURCE_DIR}/cmake/packaging/install_units.cmake\")")

  # Configs are the user's: dpkg keeps an edited one on upgrade (conffiles).
  set(conffiles "")
  foreach(d IN LISTS SEXTANT_SERVICE_DAEMONS)
    string(APPEND conffiles "/etc/sextant/${d}.conf\n")
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/packaging/conffiles "${conffiles}")
endfunction()

# The Debian package: `cpack -G DEB` in the build folder.
set(CPACK_PACKAGE_NAME sextant)
set(CPACK_PACKAGE_VENDOR "Sextant")
set(CPACK_PACKAGE_CONTACT "Sextant developers <sextant@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Real-time state estimation for robots: LCM daemons (mapper, localizer, icp-odometry, tracker) and tools")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Runtime libraries from the executables' ELF dependencies (dpkg-shlibdeps), plus lcm-logger
# and friends, which the README's workflows use.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "liblcm-bin")
# sextant-spy (lcm-spy with the message jar) needs a Java runtime and LCM's Java libraries; the
# daemons do not, so these are recommended, not required.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "default-jre-headless | java-runtime-headless, liblcm-java, libjchart2d-java")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/packaging/conffiles)
# Install with DESTDIR and the real prefix, so install_units.cmake sees /usr and writes /etc.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
include(CPack)
