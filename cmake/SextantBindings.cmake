# Message bindings for the tools people use around the daemons (the daemons stay C++):
#   Java    lcm-gen --java -> <build>/lcmtypes/sextant_lcmtypes.jar (installed to share/java),
#           for lcm-spy (tools/spy/sextant-spy) and any Java program.
#   Python  lcm-gen --python -> <build>/python/sextant_lcmtypes (an installable package), used
#           by the `sextant` Python package of tools/python.
# Each is built when its toolchain is present (SEXTANT_WITH_JAVA / SEXTANT_WITH_PYTHON = AUTO,
# ON or OFF). AUTO without the toolchain skips it and says so at configure time; with CI=true in
# the environment, or with ON, a missing toolchain is an error: CI skips nothing.
set(SEXTANT_WITH_JAVA AUTO CACHE STRING "Java message types and lcm-spy support (AUTO, ON, OFF)")
set(SEXTANT_WITH_PYTHON AUTO CACHE STRING "Python message types, tools/python and its tests (AUTO, ON, OFF)")
set_property(CACHE SEXTANT_WITH_JAVA PROPERTY STRINGS AUTO ON OFF)
set_property(CACHE SEXTANT_WITH_PYTHON PROPERTY STRINGS AUTO ON OFF)

# _sextant_binding_missing(<what> <option> <why>): skip under AUTO, fail under ON or CI=true.
function(_sextant_binding_missing what option why)
  if(${option} STREQUAL "ON" OR "$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "${what}: ${why} (${option}=${${option}}, CI=$ENV{CI}); "
                        ".ci/install-deps installs it")
  endif()
  message(STATUS "Skipped ${what}: ${why} (.ci/install-deps installs what it needs)")
endfunction()

# Java: a JDK, LCM's Java library and the chart library of lcm-spy's viewer (Debian
# default-jdk-headless, liblcm-java, libjchart2d-java).
set(SEXTANT_JAVA_ENABLED OFF)
if(SEXTANT_WITH_JAVA STREQUAL "OFF")
  _sextant_binding_missing("Java message types (sextant_lcmtypes.jar, sextant-spy)" SEXTANT_WITH_JAVA
                           "turned off")
else()
  find_package(Java 11 COMPONENTS Development QUIET)
  find_file(SEXTANT_LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
  find_file(SEXTANT_JCHART2D_JAR jchart2d.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
  if(NOT Java_JAVAC_EXECUTABLE OR NOT Java_JAR_EXECUTABLE)
    _sextant_binding_missing("Java message types (sextant_lcmtypes.jar, sextant-spy)" SEXTANT_WITH_JAVA
                             "no JDK (javac, jar) found")
  elseif(NOT SEXTANT_LCM_JAR)
    _sextant_binding_missing("Java message types (sextant_lcmtypes.jar, sextant-spy)" SEXTANT_WITH_JAVA
                             "no lcm.jar (Debian liblcm-java) found")
  elseif(NOT SEXTANT_JCHART2D_JAR)
    _sextant_binding_missing("Java message types (sextant_lcmtypes.jar, sextant-spy)" SEXTANT_WITH_JAVA
                             "no jchart2d.jar (Debian libjchart2d-java; lcm-spy's message viewer needs it)")
  else()
    include(UseJava)
    set(SEXTANT_JAVA_ENABLED ON)
    message(STATUS "Java message types: ${Java_JAVAC_EXECUTABLE}, ${SEXTANT_LCM_JAR}")
  endif()
endif()

# Python: an interpreter with venv (Debian python3, python3-venv); the packages come from PyPI
# into a virtual environment in the build folder (tools/python/requirements.txt).
set(SEXTANT_PYTHON_ENABLED OFF)
if(SEXTANT_WITH_PYTHON STREQUAL "OFF")
  _sextant_binding_missing("Python message types and tools/python" SEXTANT_WITH_PYTHON "turned off")
else()
  find_program(SEXTANT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT SEXTANT_PYTHON3)
    find_program(SEXTANT_PYTHON3 python3)
  endif()
  set(_venv_ok FALSE)
  if(SEXTANT_PYTHON3)
    execute_process(COMMAND ${SEXTANT_PYTHON3} -c "import venv, ensurepip, sys; assert sys.version_info >= (3, 9)"
                    RESULT_VARIABLE _venv_rc OUTPUT_QUIET ERROR_QUIET)
    if(_venv_rc EQUAL 0)
      set(_venv_ok TRUE)
    endif()
  endif()
  if(NOT SEXTANT_PYTHON3)
    _sextant_binding_missing("Python message types and tools/python" SEXTANT_WITH_PYTHON "no python3 found")
  elseif(NOT _venv_ok)
    _sextant_binding_missing("Python message types and tools/python" SEXTANT_WITH_PYTHON
                             "${SEXTANT_PYTHON3} is older than 3.9 or has no venv/ensurepip (Debian python3-venv)")
  else()
    set(SEXTANT_PYTHON_ENABLED ON)
    message(STATUS "Python message types: ${SEXTANT_PYTHON3}")
  endif()
endif()

# sextant_lcm_java(<target> FILES a.lcm ...): lcm-gen --java at build time, compiled into
# <build dir of the caller>/sextant_lcmtypes.jar (classes sextant.<type>), installed to
# share/java. Sets SEXTANT_LCMTYPES_JAR (cache) to the jar's path.
function(sextant_lcm_java target)
  cmake_parse_arguments(ARG "" "" "FILES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(sources "")
  set(abs_files "")
  foreach(f IN LISTS ARG_FILES)
    get_filename_component(name ${f} NAME_WE)
    list(APPEND sources ${out_dir}/sextant/${name}.java)
    list(APPEND abs_files ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endforeach()
  add_custom_command(
    OUTPUT ${sources}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${out_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
    COMMAND ${LCM_GEN_EXECUTABLE} --java --jpath ${out_dir} ${abs_files}
    DEPENDS ${abs_files}
    COMMENT "lcm-gen: Java classes for ${target}"
    VERBATIM)
  add_jar(${target} SOURCES ${sources} INCLUDE_JARS ${SEXTANT_LCM_JAR} OUTPUT_NAME sextant_lcmtypes)
  install_jar(${target} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
  get_target_property(jar ${target} JAR_FILE)
  set(SEXTANT_LCMTYPES_JAR ${jar} CACHE INTERNAL "")
endfunction()

# sextant_lcm_python(<target> FILES a.lcm ...): lcm-gen --python at build time into
# <build>/python/sextant_lcmtypes (import sextant_lcmtypes; classes sextant_lcmtypes.pose2d_t ...),
# with a pyproject.toml so `pip install <build>/python` installs it. Sets
# SEXTANT_PYTHON_TYPES_DIR (cache).
function(sextant_lcm_python target)
  cmake_parse_arguments(ARG "" "" "FILES" ${ARGN})
  set(pkg_root ${CMAKE_BINARY_DIR}/python)
  set(pkg ${pkg_root}/sextant_lcmtypes)
  set(outputs ${pkg}/__init__.py)
  set(abs_files "")
  set(imports "")
  foreach(f IN LISTS ARG_FILES)
    get_filename_component(name ${f} NAME_WE)
    list(APPEND outputs ${pkg}/sextant/${name}.py)
    list(APPEND abs_files ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    string(APPEND imports "from .sextant.${name} import ${name}\n")
  endforeach()
  # lcm-gen writes package `sextant` under the prefix: sextant_lcmtypes/sextant/<type>.py with
  # imports of sextant_lcmtypes.sextant.<type>; the top level re-exports every type (the
  # fingerprints do not depend on the package name).
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/python_init.py.in
       "\"\"\"Sextant LCM message types (generated by lcm-gen --python from lcmtypes/*.lcm).\"\"\"\n${imports}")
  configure_file(${CMAKE_SOURCE_DIR}/tools/python/lcmtypes_pyproject.toml.in ${pkg_root}/pyproject.toml @ONLY)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${pkg}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${pkg}
    COMMAND ${LCM_GEN_EXECUTABLE} --python --package-prefix sextant_lcmtypes --ppath ${pkg_root} ${abs_files}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_BINARY_DIR}/python_init.py.in ${pkg}/__init__.py
    DEPENDS ${abs_files} ${CMAKE_CURRENT_BINARY_DIR}/python_init.py.in
    COMMENT "lcm-gen: Python package sextant_lcmtypes"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS ${outputs})
  set(SEXTANT_PYTHON_TYPES_DIR ${pkg_root} CACHE INTERNAL "")
endfunction()
