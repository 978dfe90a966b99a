# cmake/SextantLayers.cmake refuses a wrong arrow and accepts the allowed ones, on a miniature
# tree (fixture/: core, daemons/runtime, two daemons a and b, tools).
foreach(arrow none tools_to_runtime core_to_tools daemon_to_daemon tools_to_daemon runtime_to_daemon)
  add_test(NAME layers_${arrow}
    COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/fixture
            -B ${CMAKE_CURRENT_BINARY_DIR}/fixture_${arrow}
            -DSEXTANT_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DFIXTURE_ARROW=${arrow})
endforeach()
set_tests_properties(layers_core_to_tools PROPERTIES
  PASS_REGULAR_EXPRESSION "layering: fixture_core \\(core/\\) links fixture_tool \\(tools/\\)")
set_tests_properties(layers_daemon_to_daemon PROPERTIES
  PASS_REGULAR_EXPRESSION "layering: fixture_daemon_a \\(daemons/a/\\) links fixture_daemon_b")
set_tests_properties(layers_tools_to_daemon PROPERTIES
  PASS_REGULAR_EXPRESSION "layering: fixture_tool \\(tools/\\) links fixture_daemon_a")
set_tests_properties(layers_runtime_to_daemon PROPERTIES
  PASS_REGULAR_EXPRESSION "layering: fixture_runtime \\(daemons/runtime/\\) links fixture_daemon_a")
