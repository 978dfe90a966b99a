# cmake -DEXE=... -DOUT=... -DDAEMON=... -P print_config.cmake
# Writes a daemon's example config from its own --print-config (so it always holds the
# daemon's defaults), with the paths a systemd unit needs.
set(args "")
if(DAEMON STREQUAL "tracker")
  # Its camera pipeline needs a trained colour model, which only the user can provide: print
  # with the camera off, then switch it back on below, pointing at the model's place.
  set(args --camera_in= --detections_in=BALL_DETECTIONS_IN)
endif()
execute_process(COMMAND ${EXE} --print-config ${args} OUTPUT_VARIABLE text RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --print-config failed (${rc}): ${err}")
endif()
if(DAEMON STREQUAL "mapper")
  # The unit's StateDirectory: maps survive restarts and reboots.
  string(REGEX REPLACE "(^|\n)snapshot_dir = [^\n]*" "\\1snapshot_dir = /var/lib/sextant/mapper"
         text "${text}")
endif()
set(note "")
if(DAEMON STREQUAL "tracker")
  string(REGEX REPLACE "(^|\n)camera_in = [^\n]*" "\\1camera_in = CAMERA" text "${text}")
  string(REGEX REPLACE "(^|\n)detections_in = [^\n]*" "\\1detections_in = \"\"" text "${text}")
  string(REGEX REPLACE "(^|\n)model = [^\n]*" "\\1model = /etc/sextant/ball_model.txt" text
         "${text}")
  string(CONCAT note "# The tracker needs a colour model: until /etc/sextant/ball_model.txt exists it\n"
                "# exits with code 2 (not restarted). Train one with sextant-train-color\n"
                "# (tools/color_training/README.md), then: systemctl restart sextant-tracker\n")
endif()
file(WRITE ${OUT} "# sextant-${DAEMON} example configuration (from sextant-${DAEMON} --print-config).\n"
                  "# key = value; the command line overrides this file. sextant-${DAEMON} --help\n"
                  "# lists every key with its range.\n${note}${text}")
