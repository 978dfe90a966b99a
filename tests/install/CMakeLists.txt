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

# SEXTANT_CORE_ONLY builds the cores with Eigen and OctoMap alone (a plain Release build: the
# sanitizer flags would need their runtime in the consumer too).
if(NOT SEXTANT_SANITIZE)
  add_test(NAME install_core_only
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_core_only.sh ${CMAKE_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/test-output/install_core_only)
  # It compiles the cores on every core: alone, so the timing-sensitive tests do not share them.
  set_tests_properties(install_core_only PROPERTIES LABELS system TIMEOUT 900 RUN_SERIAL TRUE)
endif()
