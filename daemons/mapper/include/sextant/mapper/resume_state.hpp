#pragma once
// <dir>/resume.txt: the time of the newest scan and cloud a snapshot contains, written
// (atomically) after the map files. A restarted mapper skips inputs at or before these times,
// so replaying a log after a crash (kill -9) does not count the snapshotted scans twice; live,
// every input is newer and nothing is skipped.
#include <cstdint>
#include <string>

namespace sextant::mapper {

struct ResumeState {
  std::int64_t grid_utime = INT64_MIN;    // [us] newest laser scan in the grid snapshot
  std::int64_t octree_utime = INT64_MIN;  // [us] newest point cloud in the 3D snapshot
};

[[nodiscard]] std::string save_resume_state(const std::string& dir, const ResumeState& s);
// "" when read, "absent" when there is none, else an error naming the file and line.
[[nodiscard]] std::string load_resume_state(const std::string& dir, ResumeState& s);

}  // namespace sextant::mapper
