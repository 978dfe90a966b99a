# Run at install time (install(CODE) includes it), so paths follow the prefix actually used:
# `cmake --install build --prefix P` puts configs in P/etc/sextant; the /usr prefix (the .deb)
# puts them in /etc/sextant, as GNUInstallDirs does for CMAKE_INSTALL_FULL_SYSCONFDIR.
# file(INSTALL) adds $DESTDIR itself (CPack stages the .deb that way).
# In: SEXTANT_CONFS (generated configs), SEXTANT_DAEMONS, SEXTANT_SOURCE_DIR, SEXTANT_BINARY_DIR.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(SEXTANT_ETC "/etc/sextant")
else()
  set(SEXTANT_ETC "${CMAKE_INSTALL_PREFIX}/etc/sextant")
endif()
set(SEXTANT_BIN "${CMAKE_INSTALL_PREFIX}/bin")
set(unit_dir "${SEXTANT_BINARY_DIR}/systemd-install")
file(REMOVE_RECURSE "${unit_dir}")
set(units "")
foreach(SEXTANT_DAEMON IN LISTS SEXTANT_DAEMONS)
  configure_file("${SEXTANT_SOURCE_DIR}/cmake/packaging/sextant-daemon.service.in"
                 "${unit_dir}/sextant-${SEXTANT_DAEMON}.service" @ONLY)
  list(APPEND units "${unit_dir}/sextant-${SEXTANT_DAEMON}.service")
endforeach()
configure_file("${SEXTANT_SOURCE_DIR}/cmake/packaging/sextant.target.in"
               "${unit_dir}/sextant.target" @ONLY)
list(APPEND units "${unit_dir}/sextant.target")
file(INSTALL ${SEXTANT_CONFS} DESTINATION "${SEXTANT_ETC}")
file(INSTALL ${units} DESTINATION "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
