#pragma once
// Relative pose error over fixed-length segments of a reference trajectory (the KITTI odometry
// metric, in 2D): for every start i, j is the first later pose whose reference path length
// from i reaches `length`; the error is E = (G_i^-1 G_j)^-1 (P_i^-1 P_j) for reference G and
// estimate P. Reported: mean |t(E)| [m], mean |theta(E)| [rad] over all such segments.
#include <Eigen/Geometry>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace sextant::icp_tools {

struct SegmentErrors {
  std::size_t segments = 0;
  double mean_translation = 0.0;  // [m]
  double mean_heading = 0.0;      // [rad]
  double rms_translation = 0.0;   // [m]
};

[[nodiscard]] SegmentErrors segment_errors(std::span<const Eigen::Isometry2d> reference,
                                           std::span<const Eigen::Isometry2d> estimate,
                                           double length);
// 3D: the same metric; "heading" is the rotation angle of E (axis-angle norm) [rad].
[[nodiscard]] SegmentErrors segment_errors(std::span<const Eigen::Isometry3d> reference,
                                           std::span<const Eigen::Isometry3d> estimate,
                                           double length);

// Segment lengths written "L1,L2,..." (the tools' --segments), each a finite number > 0 [m].
// Returns "" and fills `lengths`, or an error naming the bad item (`lengths` then unspecified).
[[nodiscard]] std::string parse_segment_lengths(const std::string& text,
                                                std::vector<double>& lengths);

}  // namespace sextant::icp_tools
