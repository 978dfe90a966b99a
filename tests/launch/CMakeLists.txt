# sextant-launch on the build tree's daemons (launch_test.sh): restart after SIGKILL with
# backoff, signal forwarding, errors naming the stack file and line, no orphan after SIGKILL.
foreach(case restart signals errors orphans)
  add_test(NAME launch_${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh ${case} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/test-output/launch)
  set_tests_properties(launch_${case} PROPERTIES TIMEOUT 120 LABELS system)
endforeach()
