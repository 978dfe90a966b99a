#pragma once
// The whole command line of sextant-logplayer and sextant-log-convert: the two executables are
// the same program, the converter writing a log instead of publishing.

namespace sextant::logplayer {

// Parses argv, installs SIGINT/SIGTERM handlers (without SA_RESTART, so the player's sleeps
// return and see the stop flag), runs the player and returns the process exit code:
// 0 done, 1 run-time error (file, LCM), 2 bad command line.
[[nodiscard]] int player_command(int argc, char** argv, bool converter);

}  // namespace sextant::logplayer
