# The shared daemon runtime (parameters from sextant::io_params): LCM loop, typed subscriptions/publishers, status,
# lockstep replay. Every daemon links sextant::daemon_runtime.
add_library(sextant_daemon_runtime STATIC
  src/latency_window.cpp
  src/channels.cpp
  src/queue_admission.cpp
  src/daemon_loop.cpp
  src/status.cpp
  src/lockstep_replay.cpp
  src/wire_guard.cpp
  src/array_sizes.cpp
  src/service_notify.cpp)
target_include_directories(sextant_daemon_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_daemon_runtime PUBLIC PkgConfig::LCM sextant::lcmtypes sextant::io_params
                      sextant::allocation_counter PRIVATE PkgConfig::SYSTEMD sextant::io_lcm_log)
sextant_lcm_wire_tables(sextant_daemon_runtime)
sextant_target_warnings(sextant_daemon_runtime)
add_library(sextant::daemon_runtime ALIAS sextant_daemon_runtime)
