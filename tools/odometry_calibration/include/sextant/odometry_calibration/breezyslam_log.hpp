#pragma once
// Reader of BreezySLAM's logs (simondlevy/BreezySLAM, examples/exp*.dat; read as its
// examples/pltslamshow.py reads them): one line per scan, whitespace-separated integers:
//   token 0: timestamp [us]; tokens 2, 3: left and right cumulative wheel encoder counts;
//   tokens 24 .. 24+681: 682 ranges of a Hokuyo URG-04LX [mm], 0 = no return.
// The scan covers 240 degrees, beam i at -120 + 240 i / 681 degrees, counter-clockwise
// (URG-04LX data sheet; BreezySLAM's URG04LX laser model). The robot's published parameters:
// wheel radius 77 mm, half axle 165 mm, 2000 counts per revolution, laser 145 mm ahead of the
// wheel axle.
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::odometry_calibration {

struct BreezySlamRecord {
  std::int64_t utime = 0;            // [us]
  std::int64_t left = 0, right = 0;  // [counts]
  std::vector<float> ranges;         // [m], 682 beams; 0 = no return
};

inline constexpr int kBreezySlamBeams = 682;
inline constexpr double kBreezySlamFovDeg = 240.0;

// Reads every line of `path`. "" on success, else "path:line: problem".
[[nodiscard]] std::string read_breezyslam_log(const std::string& path,
                                              std::vector<BreezySlamRecord>& out);

}  // namespace sextant::odometry_calibration
