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

# tools/two-host-stack on a short simulated log: robot and base network namespaces joined by
# a veth pair, a clean link and (with nft) 5 % packet loss.
add_test(NAME two_host_stack
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/two_host_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/test-output/two_host)
set_tests_properties(two_host_stack PROPERTIES TIMEOUT 240 LABELS system SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)
