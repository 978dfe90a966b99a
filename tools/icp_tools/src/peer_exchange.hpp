#pragma once
// Files through which sextant-lidar-odometry-eval hands its input to another odometry (a peer
// such as KISS-ICP, tests/bench/icp/kiss_icp_radish.py) and scores that peer's answer with its
// own reference association and segment errors.
//
// Scan file (`--scans-out`), native byte order (written and read on one machine):
//   8 bytes "SXSCAN2D", then per scan in processing order:
//   uint64 raw_index, float64 stamp [s] (ipc timestamp), float64 x, y, theta of the raw log's
//   laser pose (odometry frame) [m, m, rad], uint64 n, n x (float64 x, float64 y) [m]: the
//   laser-frame points the eval's own odometry is given for that scan (no-return beams dropped).
// Pose table (`--trajectory` writes it, `--peer-trajectory` reads it), text, one line per scan:
//   raw_index x y theta        [m, m, rad]; '#' lines and blank lines are skipped.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <vector>

namespace sextant::icp_tools {

inline constexpr char kScanFileMagic[8] = {'S', 'X', 'S', 'C', 'A', 'N', '2', 'D'};

void write_scan_file_header(std::ostream& out);
void write_scan_record(std::ostream& out, std::uint64_t raw_index, double stamp,
                       const Eigen::Isometry2d& laser_pose,
                       std::span<const Eigen::Vector2d> points);

// Reads a pose table that must hold every raw index in [0, n) exactly once. "" on success, else
// "<file>:<line>: <what>" (or "<file>: <what>" for a missing index). `out` has n poses after
// success; theta is wrapped by the rotation, so any real value is accepted.
[[nodiscard]] std::string read_pose_table(const std::string& path, std::size_t n,
                                          std::vector<Eigen::Isometry2d>& out);

}  // namespace sextant::icp_tools
