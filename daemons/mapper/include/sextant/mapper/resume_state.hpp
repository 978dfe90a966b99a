#pragma once
// The time of the newest scan and cloud a snapshot contains (kept in the verified snapshot's
// manifest, verified_snapshot.hpp). A restarted mapper skips inputs at or before these times,
// so replaying a log after a crash (kill -9) does not count the snapshotted scans twice; live,
// every input is newer and nothing is skipped.
#include <cstdint>

namespace sextant::mapper {

struct ResumeState {
  std::int64_t grid_utime = INT64_MIN;    // [us] newest laser scan in the grid snapshot
  std::int64_t octree_utime = INT64_MIN;  // [us] newest point cloud in the 3D snapshot
};

}  // namespace sextant::mapper
