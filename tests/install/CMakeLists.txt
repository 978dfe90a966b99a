# Installation as a user meets it (test_install.sh says what is checked). Label `system`.
if(SEXTANT_SANITIZE)
  # The consumer links the staged static libraries, built with the sanitizers.
  set(consumer_flags "-fsanitize=address,undefined")
else()
  set(consumer_flags "")
endif()
add_test(NAME install_stage_consumer_units_deb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/test-output/install "${consumer_flags}")
set_tests_properties(install_stage_consumer_units_deb PROPERTIES LABELS system TIMEOUT 600
  RESOURCE_LOCK sextant_install)
