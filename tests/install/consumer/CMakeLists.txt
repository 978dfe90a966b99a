# A project outside Sextant that uses an installed Sextant: find_package + one core target.
cmake_minimum_required(VERSION 3.22)
project(sextant_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Sextant 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Sextant::occupancy_grid Sextant::lcmtypes)
