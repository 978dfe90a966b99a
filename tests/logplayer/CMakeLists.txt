sextant_test(test_logplayer
  SOURCES test_logplayer_convert.cpp test_logplayer_units.cpp
  DEPS sextant::logplayer
  TIMEOUT 120)

# Multi-process round trip (player -> udpm -> lcm-logger) inside `unshare -n`; exit 77 = skipped.
add_test(NAME logplayer_netns_roundtrip
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/netns_roundtrip.sh $<TARGET_FILE_DIR:sextant-logplayer>
          ${SEXTANT_SHARED_DATA_DIR} ${CMAKE_BINARY_DIR}/test-output/logplayer_netns_roundtrip)
set_tests_properties(logplayer_netns_roundtrip PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
