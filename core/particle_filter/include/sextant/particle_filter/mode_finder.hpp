#pragma once
// Modes of a weighted particle cloud: connected components of occupied (x, y, theta) bins.
// Bins are cells of bin_xy x bin_xy [m] times 2 pi / theta_bins [rad] (heading wraps around);
// two occupied bins are connected when they touch (26 neighbours; 8 when theta_bins is 1, i.e.
// heading ignored). Each component is a cluster; its weight is the sum of its particles'
// weights, its pose the weighted mean (circular mean atan2(sum w sin, sum w cos) for heading).
// A cluster holding at least min_weight of the total weight is a mode.
// Cost: one hash insert per particle, 26 look-ups per occupied bin, one pass to sum.
// Memory: every buffer is sized from the capacity at construction; find() never allocates.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sextant/particle_filter/bin_table.hpp"
#include "sextant/particle_filter/pose2.hpp"

namespace sextant::particle_filter {

struct ModeFinderConfig {
  double bin_xy = 0.5;  // [m] amcl's pf cluster bin
  // Heading bins over the full circle (22.5 deg at 16): a look-alike rotated by 90 deg at the
  // same place is a separate mode; a tracking cloud (heading std of 1-2 deg) stays one.
  int theta_bins = 16;
  double min_weight = 0.05;  // a cluster with less of the total weight is not counted as a mode

  [[nodiscard]] std::string validate() const;
};

struct Mode {
  Pose2 pose;           // weighted mean, map frame
  double weight = 0.0;  // fraction of the total weight (0 = no such cluster)
  int particles = 0;
};

struct ModeSummary {
  int clusters = 0;              // connected components found
  int modes = 0;                 // clusters with weight >= min_weight
  std::array<Mode, 2> top{};     // the two heaviest clusters, heaviest first
  std::int32_t best_label = -1;  // cluster label of top[0] (see ModeFinder::label_of)
};

class ModeFinder {
 public:
  // capacity: the largest particle count find() will be given.
  explicit ModeFinder(std::size_t capacity);

  // Clusters the cloud. The spans must have equal sizes <= capacity; weights need not sum to 1
  // (mode weights are fractions of their sum). Returns an empty summary for an empty cloud or
  // a zero total weight.
  [[nodiscard]] ModeSummary find(std::span<const double> x, std::span<const double> y,
                                 std::span<const double> theta, std::span<const double> w,
                                 const ModeFinderConfig& config) noexcept;
  // The cluster label of particle i of the last find().
  [[nodiscard]] std::int32_t label_of(std::size_t i) const noexcept {
    return bin_label_[static_cast<std::size_t>(bin_of_particle_[i])];
  }

 private:
  std::size_t capacity_;
  BinTable bins_;
  std::vector<std::int32_t> bin_of_particle_, bin_label_, bfs_queue_;
  std::vector<double> bin_weight_;
  std::vector<double> label_w_, label_x_, label_y_, label_s_, label_c_;  // per-cluster sums
  std::vector<int> label_n_;
};

}  // namespace sextant::particle_filter
