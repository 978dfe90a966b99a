# sextant::io_lcm_log against liblcm (the independent implementation that writes the logs).
sextant_test(test_io_lcm_log
  SOURCES test_lcm_log_reader.cpp
  DEPS sextant::io_lcm_log PkgConfig::LCM sextant::allocation_counter
  TIMEOUT 120)

# Every executable that reads LCM logs, run on a log with a hostile length field.
set(_readers sextant-mapper sextant-localizer sextant-icp-odometry sextant-tracker sextant-log-convert sextant-logplayer
             sextant-lcmlog-diff sextant-localizer-tum)
sextant_test(test_io_lcm_log_readers
  SOURCES test_log_readers_hostile.cpp
  DEPS PkgConfig::LCM
  TIMEOUT 300)
target_compile_definitions(test_io_lcm_log_readers PRIVATE
  SEXTANT_MAPPER_EXE="$<TARGET_FILE:sextant-mapper>"
  SEXTANT_LOCALIZER_EXE="$<TARGET_FILE:sextant-localizer>"
  SEXTANT_ICP_ODOMETRY_EXE="$<TARGET_FILE:sextant-icp-odometry>"
  SEXTANT_TRACKER_EXE="$<TARGET_FILE:sextant-tracker>"
  SEXTANT_LOG_CONVERT_EXE="$<TARGET_FILE:sextant-log-convert>"
  SEXTANT_LOGPLAYER_EXE="$<TARGET_FILE:sextant-logplayer>"
  SEXTANT_LCMLOG_DIFF_EXE="$<TARGET_FILE:sextant-lcmlog-diff>"
  SEXTANT_LOCALIZER_TUM_EXE="$<TARGET_FILE:sextant-localizer-tum>")
add_dependencies(test_io_lcm_log_readers ${_readers})
