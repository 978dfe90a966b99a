#pragma once
// TUM RGB-D trajectory format (as read by evo): one line per pose,
//   "timestamp tx ty tz qx qy qz qw"   [s since the Unix epoch, m, unit quaternion]
// Planar poses: z = 0, q = (0, 0, sin(theta/2), cos(theta/2)).
#include <filesystem>
#include <string>
#include <vector>

#include "sextant/sim/simulation.hpp"

namespace sextant::sim {

[[nodiscard]] std::string format_tum(const std::vector<TruthSample>& samples);
// format_tum + atomic write; "" or an error naming the file.
[[nodiscard]] std::string write_tum(const std::filesystem::path& path,
                                    const std::vector<TruthSample>& samples);

}  // namespace sextant::sim
