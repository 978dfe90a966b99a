# icp-odometry daemon: units, lockstep runs on simulator logs, robustness, 3D and live processes,
# and a real-log slice (intel.clf, skipped without the data folder).
sextant_test(test_icp_daemon_units
  SOURCES test_icp_daemon_units.cpp
  DEPS sextant::icp_odometry_daemon_lib sextant::allocation_counter
  TIMEOUT 60)
foreach(t lockstep robustness processes)
  sextant_test(test_icp_daemon_${t}
    SOURCES test_icp_daemon_${t}.cpp
    DEPS sextant::icp_odometry_daemon_lib sextant::lcmtypes PkgConfig::LCM
    TIMEOUT 300)
  add_dependencies(test_icp_daemon_${t} sextant-icp-odometry sextant-sim)
endforeach()
add_dependencies(test_icp_daemon_processes sextant-lidar3d-sim sextant-logplayer)
sextant_test(test_icp_daemon_intel
  SOURCES test_icp_daemon_intel.cpp
  DEPS sextant::icp_odometry_daemon_lib sextant::lcmtypes sextant::datasets PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_icp_daemon_intel sextant-icp-odometry sextant-log-convert)
# The odometry plausibility gate: units and a lockstep run with an absurd odometry sample.
sextant_test(test_icp_daemon_gate
  SOURCES test_icp_daemon_gate.cpp
  DEPS sextant::icp_odometry_daemon_lib sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 300)
add_dependencies(test_icp_daemon_gate sextant-icp-odometry sextant-sim)
