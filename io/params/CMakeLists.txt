# Parameter tables: config files, command lines, --help and --print-config for every executable.
sextant_io_library(params SOURCES src/params.cpp)
