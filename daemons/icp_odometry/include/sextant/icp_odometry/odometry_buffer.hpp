#pragma once
// A fixed-capacity ring of wheel-odometry poses (odometry2d_t's x, y, theta in the odometry
// frame), looked up at scan times: linear interpolation between the two bracketing samples
// (heading along the shorter arc), or linear extrapolation for a scan at most
// `max_extrapolation` newer than the newest sample (odometry published at or after the scan has
// not arrived yet). The extrapolation's velocity comes from the newest sample and the newest one
// at least `min_baseline` older: logged stamps can be bunched (intel.clf has ODOM records
// 0.1 ms apart that are 20 ms of motion apart), and extrapolating 0.1 s from such a pair
// multiplies that motion by 1000 (a 20 m guess; tests/icp_daemon/test_icp_daemon_intel.cpp).
// Units: us, m, rad. No allocation after construction.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sextant::icp_odometry {

struct StampedPose2 {
  std::int64_t utime = 0;  // [us]
  double x = 0.0;          // [m]
  double y = 0.0;          // [m]
  double theta = 0.0;      // [rad]
};

enum class OdometryLookup : std::uint8_t {
  kOk,      // interpolated or extrapolated
  kEmpty,   // no sample yet
  kTooOld,  // before the oldest sample kept
  kTooNew,  // newer than the newest sample by more than max_extrapolation, or no sample kept
            // at least min_baseline before the newest one (one sample only, a burst)
};

class OdometryBuffer {
 public:
  // capacity >= 2 samples (the daemon keeps 2 s at 100 Hz: 256). min_baseline [us] >= 0: the
  // shortest time between the two samples an extrapolation uses (0 = the newest two).
  explicit OdometryBuffer(std::size_t capacity, std::int64_t min_baseline = 0);

  // false (and nothing stored) for a non-finite pose or a utime not after the newest one.
  [[nodiscard]] bool push(const StampedPose2& sample);
  // Forgets every sample (after a jump in the odometry or in time: no lookup may span it).
  void clear() noexcept {
    head_ = 0;
    size_ = 0;
  }
  [[nodiscard]] OdometryLookup at(std::int64_t utime, std::int64_t max_extrapolation,
                                  StampedPose2& out) const;

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] std::int64_t newest_utime() const noexcept;

 private:
  [[nodiscard]] const StampedPose2& get(std::size_t i) const {
    return ring_[(head_ + i) % ring_.size()];
  }
  std::vector<StampedPose2> ring_;
  std::size_t head_ = 0;  // oldest
  std::size_t size_ = 0;
  std::int64_t min_baseline_ = 0;
};

// Pose between a (s = 0) and b (s = 1); s outside [0, 1] extrapolates.
[[nodiscard]] StampedPose2 blend(const StampedPose2& a, const StampedPose2& b, std::int64_t utime);

}  // namespace sextant::icp_odometry
