# sextant-monitor: StatusBoard on encoded payloads (unit), and the executable against running
# daemons inside a private network namespace, also under tmux (system).
sextant_test(test_status_board SOURCES test_status_board.cpp DEPS sextant::monitor TIMEOUT 60)
foreach(case once tmux)
  add_test(NAME monitor_${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/monitor_test.sh ${case} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/test-output/monitor)
  set_tests_properties(monitor_${case} PROPERTIES TIMEOUT 120 LABELS system SKIP_RETURN_CODE 77
                       RUN_SERIAL TRUE)
endforeach()
