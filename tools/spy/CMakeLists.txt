# sextant-spy: the stock lcm-spy with Sextant's Java message types on the class path (README.md).
# Built only with the Java bindings (cmake/SextantBindings.cmake).
if(NOT SEXTANT_JAVA_ENABLED)
  return()
endif()
# One script for the build tree and the install: it looks for the jar next to itself first
# (<prefix>/bin/../share/java), then in this build tree.
set(SEXTANT_SPY_BUILD_JAR ${SEXTANT_LCMTYPES_JAR})
set(SEXTANT_SPY_LCM_JAR ${SEXTANT_LCM_JAR})
set(SEXTANT_SPY_JCHART2D_JAR ${SEXTANT_JCHART2D_JAR})
set(SEXTANT_SPY_JAVA ${Java_JAVA_EXECUTABLE})
configure_file(sextant-spy.in ${CMAKE_CURRENT_BINARY_DIR}/sextant-spy @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
               WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/sextant-spy DESTINATION ${CMAKE_INSTALL_BINDIR})
