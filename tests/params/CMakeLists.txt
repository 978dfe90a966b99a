# Tests of io/params: parameter tables, config files and command lines.
sextant_test(test_params SOURCES test_params.cpp DEPS sextant::io_params TIMEOUT 60)
