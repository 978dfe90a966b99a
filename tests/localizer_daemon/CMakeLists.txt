# localizer daemon: tile assembly (in-process), lockstep replays of simulator logs, input
# handling, and a live multi-process run in a private network namespace.
sextant_test(test_localizer_tiles
  SOURCES test_localizer_tiles.cpp
  DEPS sextant::localizer_daemon_lib sextant::allocation_counter ZLIB::ZLIB
  TIMEOUT 60)
sextant_test(test_localizer_lockstep
  SOURCES test_localizer_lockstep.cpp
  DEPS sextant::particle_filter sextant::io_map sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
sextant_test(test_localizer_inputs
  SOURCES test_localizer_inputs.cpp
  DEPS sextant::io_map sextant::lcmtypes PkgConfig::LCM ZLIB::ZLIB
  TIMEOUT 300)
sextant_test(test_localizer_live
  SOURCES test_localizer_live.cpp
  DEPS sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
foreach(t lockstep inputs live)
  add_dependencies(test_localizer_${t} sextant-localizer sextant-sim)
endforeach()
add_dependencies(test_localizer_live sextant-logplayer)
add_dependencies(test_localizer_lockstep sextant-icp-odometry)
sextant_test(test_localizer_gate
  SOURCES test_localizer_gate.cpp
  DEPS sextant::localizer_daemon_lib sextant::trajectory_eval sextant::allocation_counter
  TIMEOUT 300)
sextant_test(test_localizer_robustness
  SOURCES test_localizer_robustness.cpp
  DEPS sextant::particle_filter sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_localizer_robustness sextant-localizer sextant-sim)
