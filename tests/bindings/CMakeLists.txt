# Message bindings outside C++ (cmake/SextantBindings.cmake): the same multi-channel logs
# (make-fixture-logs: simulator and every daemon in lockstep, camera frames through the tracker)
# decoded by the C++ dump tool, by Java through sextant_lcmtypes.jar and lcm-spy under Xvfb, and
# by the Python package (pytest: agreement with the C++ tools, TUM, MCAP, plots).
set(SEXTANT_FIXTURE_DIR ${CMAKE_BINARY_DIR}/test-output/bindings/logs)
add_test(NAME bindings_fixture_logs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make-fixture-logs ${SEXTANT_FIXTURE_DIR} ${CMAKE_BINARY_DIR}
          ${SEXTANT_SHARED_DATA_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(bindings_fixture_logs PROPERTIES FIXTURES_SETUP sextant_fixture_logs TIMEOUT 300
  LABELS bindings)
set(with_logs ${CMAKE_CURRENT_SOURCE_DIR}/with-fixture-logs ${SEXTANT_FIXTURE_DIR}/logs.txt)

# The C++ decoding every event (the reference the Python test compares with).
add_test(NAME bindings_cpp_dump COMMAND ${with_logs} $<TARGET_FILE:sextant-lcmlog-dump>)
set_tests_properties(bindings_cpp_dump PROPERTIES FIXTURES_REQUIRED sextant_fixture_logs TIMEOUT 120
  LABELS bindings)

# ... and reports garbled payloads (exit status 1).
# Exactly status 1 (not a usage error, a missing file or a crash) and some "type":null lines.
add_test(NAME bindings_cpp_dump_garbled
  COMMAND sh -c "$0 \"$1\" > \"$1.json\"; rc=$?; [ $rc -eq 1 ] && grep -q '\"type\":null' \"$1.json\""
          $<TARGET_FILE:sextant-lcmlog-dump> ${SEXTANT_FIXTURE_DIR}/garbled.lcmlog)
set_tests_properties(bindings_cpp_dump_garbled PROPERTIES FIXTURES_REQUIRED sextant_fixture_logs
  TIMEOUT 60 LABELS bindings)

if(SEXTANT_JAVA_ENABLED)
  add_jar(sextant_java_binding_tests SOURCES LogDecode.java SpyShot.java
          INCLUDE_JARS sextant_lcmtypes_java ${SEXTANT_LCM_JAR})
  get_target_property(test_jar sextant_java_binding_tests JAR_FILE)
  set(java_cp "${SEXTANT_LCM_JAR}:${SEXTANT_JCHART2D_JAR}:${SEXTANT_LCMTYPES_JAR}:${test_jar}")
  add_test(NAME bindings_java_decode
    COMMAND ${with_logs} ${Java_JAVA_EXECUTABLE} -Xmx256m -cp ${java_cp} LogDecode ${SEXTANT_LCMTYPES_JAR})
  set_tests_properties(bindings_java_decode PROPERTIES FIXTURES_REQUIRED sextant_fixture_logs
    TIMEOUT 120 LABELS bindings)
  add_test(NAME bindings_java_decode_garbled
    COMMAND ${Java_JAVA_EXECUTABLE} -Xmx256m -cp ${java_cp} LogDecode ${SEXTANT_LCMTYPES_JAR}
            ${SEXTANT_FIXTURE_DIR}/garbled.lcmlog)
  set_tests_properties(bindings_java_decode_garbled PROPERTIES FIXTURES_REQUIRED sextant_fixture_logs
    TIMEOUT 60 LABELS bindings PASS_REGULAR_EXPRESSION "total [0-9]+ failures [1-9][0-9]*")
  add_test(NAME bindings_java_spy
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/spy-under-xvfb ${CMAKE_BINARY_DIR}/test-output/bindings/spy
            ${SEXTANT_FIXTURE_DIR}/stack.lcmlog ${Java_JAVA_EXECUTABLE} ${java_cp}
            ${CMAKE_BINARY_DIR}/tools/spy/sextant-spy)
  set_tests_properties(bindings_java_spy PROPERTIES FIXTURES_REQUIRED sextant_fixture_logs TIMEOUT 180
    SKIP_RETURN_CODE 77 LABELS bindings)
endif()

if(SEXTANT_PYTHON_ENABLED)
  set(venv ${CMAKE_BINARY_DIR}/python-venv)
  add_test(NAME bindings_python_venv
    COMMAND ${CMAKE_SOURCE_DIR}/tools/python/setup-venv ${venv} ${SEXTANT_PYTHON_TYPES_DIR}
            ${SEXTANT_PYTHON3})
  set_tests_properties(bindings_python_venv PROPERTIES FIXTURES_SETUP sextant_python_venv TIMEOUT 600
    LABELS bindings)
  add_test(NAME bindings_python_pytest
    COMMAND ${venv}/bin/python -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tools/python/tests)
  set_tests_properties(bindings_python_pytest PROPERTIES
    FIXTURES_REQUIRED "sextant_fixture_logs;sextant_python_venv" TIMEOUT 600 LABELS bindings
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;SEXTANT_FIXTURE_DIR=${SEXTANT_FIXTURE_DIR};SEXTANT_BINARY_DIR=${CMAKE_BINARY_DIR};SEXTANT_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output/bindings/python")
endif()
