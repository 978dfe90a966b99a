# Start-up of every daemon (through the shared runtime) and of the converter on hostile files:
# config paths that are not regular files or too large, sizes that do not fit in memory, an
# output log that is the input log, a snapshot_dir that is a file, stale save temporaries.
set(_startup_exes sextant-mapper sextant-localizer sextant-icp-odometry sextant-tracker sextant-odometry sextant-log-convert)
sextant_test(test_daemon_startup
  SOURCES test_daemon_startup.cpp
  DEPS PkgConfig::LCM
  TIMEOUT 300)
target_compile_definitions(test_daemon_startup PRIVATE
  SEXTANT_MAPPER_EXE="$<TARGET_FILE:sextant-mapper>"
  SEXTANT_LOCALIZER_EXE="$<TARGET_FILE:sextant-localizer>"
  SEXTANT_ICP_ODOMETRY_EXE="$<TARGET_FILE:sextant-icp-odometry>"
  SEXTANT_TRACKER_EXE="$<TARGET_FILE:sextant-tracker>"
  SEXTANT_ODOMETRY_EXE="$<TARGET_FILE:sextant-odometry>"
  SEXTANT_LOG_CONVERT_EXE="$<TARGET_FILE:sextant-log-convert>")
add_dependencies(test_daemon_startup ${_startup_exes})
