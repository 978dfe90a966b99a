# Fault campaign: mutated logs, time faults, corrupt snapshots, maps and colour models, and kill -9
# through the real daemon executables in lockstep; one table, targets asserted (README.md).
sextant_test(test_fault_campaign
  SOURCES test_fault_campaign.cpp
  DEPS sextant::map_tools sextant::io_map sextant::lcmtypes PkgConfig::LCM
  TIMEOUT 900)
target_compile_definitions(test_fault_campaign PRIVATE
  SEXTANT_MAPPER_EXE="$<TARGET_FILE:sextant-mapper>"
  SEXTANT_ICP_EXE="$<TARGET_FILE:sextant-icp-odometry>"
  SEXTANT_ODOMETRY_EXE="$<TARGET_FILE:sextant-odometry>"
  SEXTANT_LOCALIZER_EXE="$<TARGET_FILE:sextant-localizer>"
  SEXTANT_TRACKER_EXE="$<TARGET_FILE:sextant-tracker>"
  SEXTANT_TRAIN_COLOR_EXE="$<TARGET_FILE:sextant-train-color>"
  SEXTANT_LOG_CONVERT_EXE="$<TARGET_FILE:sextant-log-convert>"
  SEXTANT_SIM_EXE="$<TARGET_FILE:sextant-sim>")
add_dependencies(test_fault_campaign sextant-mapper sextant-icp-odometry sextant-odometry
                 sextant-localizer sextant-tracker sextant-train-color sextant-log-convert
                 sextant-sim)
