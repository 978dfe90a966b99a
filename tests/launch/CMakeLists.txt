# sextant-launch on the build tree's daemons (launch_test.sh, label system): restart after
# SIGKILL with backoff, signal forwarding, errors naming the stack file and line, no orphan
# after SIGKILL; the stack file reader and executable lookup in-process (test_stack_file).
foreach(case restart signals errors orphans)
  add_test(NAME launch_${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh ${case} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/test-output/launch)
  set_tests_properties(launch_${case} PROPERTIES TIMEOUT 120 LABELS system)
endforeach()

sextant_test(test_stack_file SOURCES test_stack_file.cpp DEPS sextant::launch TIMEOUT 60)
