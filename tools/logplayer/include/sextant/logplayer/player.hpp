#pragma once
// The replay / conversion loop shared by sextant-logplayer and sextant-log-convert.
#include <atomic>
#include <ostream>

#include "sextant/logplayer/player_options.hpp"

namespace sextant::logplayer {

// Runs to the end of the input (or of --end, or until `stop`). Progress and the summary go to
// `log` (stderr in the tools). Returns the process exit status: 0 done or stopped, 1 bad input
// or an output that cannot be written (message names the file, and the line for text logs).
// With --write the output is removed again if the input turns out to be bad.
[[nodiscard]] int run_player(const PlayerOptions& options, const std::atomic<bool>& stop,
                             std::ostream& log);

}  // namespace sextant::logplayer
