# Not an estimator: the probe tests and daemons link to prove a step allocates nothing.
# OBJECT library so the replacement allocator is always linked in, never dropped as unused.
add_library(sextant_allocation_counter OBJECT src/allocation_counter.cpp)
target_include_directories(sextant_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
sextant_target_warnings(sextant_allocation_counter)
add_library(sextant::allocation_counter ALIAS sextant_allocation_counter)
