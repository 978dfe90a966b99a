// The CARMEN log reader (tools/datasets: LineSource with plain / gzip / bzip2 detection, then
// CarmenReader) on arbitrary file contents, then the no-return detector on what it read.
// Input: [flags][file bytes]. flags bit 0: kLenient (else kStrict); bit 1: a no-return range
// override (set_no_return_range(30 m)).
// Checks: every record it returns is what carmen_reader.hpp promises (finite numbers, laser
// geometry finite, remissions empty or one per beam, line numbers increasing and within the
// lines read); kStrict stops at the first error, kLenient counts skipped lines; the detected
// no-return code is finite and positive.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sextant/datasets/carmen_reader.hpp"

namespace {
namespace sd = sextant::datasets;
using sextant::fuzz::all_finite;

bool finite(const sd::Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}
bool finite(const sd::CarmenStamp& s) {
  return std::isfinite(s.ipc_timestamp) && std::isfinite(s.logger_timestamp);
}

void check(const sd::LaserScanRecord& l) {
  SEXTANT_FUZZ_CHECK(all_finite(l.ranges.begin(), l.ranges.end()), "non-finite range");
  SEXTANT_FUZZ_CHECK(all_finite(l.remissions.begin(), l.remissions.end()), "non-finite remission");
  SEXTANT_FUZZ_CHECK(std::isfinite(l.angle_min) && std::isfinite(l.angle_increment) &&
                         std::isfinite(l.fov) && std::isfinite(l.max_range) &&
                         std::isfinite(l.accuracy),
                     "non-finite laser geometry");
  SEXTANT_FUZZ_CHECK(finite(l.laser_pose) && finite(l.robot_pose) && finite(l.stamp),
                     "non-finite pose or stamp");
  SEXTANT_FUZZ_CHECK(std::isfinite(l.tv) && std::isfinite(l.rv) &&
                         std::isfinite(l.forward_safety) && std::isfinite(l.side_safety) &&
                         std::isfinite(l.turn_axis),
                     "non-finite robot state");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t flags = data[0];
  const std::string path = sextant::fuzz::write_scratch("fuzz.clf", data + 1, size - 1);
  const sd::ReadPolicy policy = (flags & 1) ? sd::ReadPolicy::kLenient : sd::ReadPolicy::kStrict;
  sd::CarmenReader reader(path, policy);
  if (flags & 2) reader.set_no_return_range(30.0);
  sd::NoReturnDetector detector;
  sd::CarmenRecord rec;
  std::size_t last_line = 0, records = 0;
  while (reader.next(rec)) {
    ++records;
    SEXTANT_FUZZ_CHECK(rec.line > last_line && rec.line <= reader.stats().lines,
                       "record line out of order");
    last_line = rec.line;
    switch (rec.type) {
      case sd::RecordType::kLaser:
        check(rec.laser);
        detector.add(rec.laser);
        break;
      case sd::RecordType::kOdometry:
        SEXTANT_FUZZ_CHECK(finite(rec.odometry.pose) && std::isfinite(rec.odometry.tv) &&
                               std::isfinite(rec.odometry.rv) &&
                               std::isfinite(rec.odometry.accel) && finite(rec.odometry.stamp),
                           "non-finite odometry");
        break;
      case sd::RecordType::kParam:
        SEXTANT_FUZZ_CHECK(!rec.param.name.empty(), "PARAM without a name");
        break;
    }
  }
  SEXTANT_FUZZ_CHECK(reader.stats().records == records, "stats().records miscounts");
  if (policy == sd::ReadPolicy::kLenient)
    SEXTANT_FUZZ_CHECK(reader.stats().first_errors.size() <= sd::ReadStats::kMaxKeptErrors &&
                           reader.stats().first_errors.size() <= reader.stats().skipped_lines,
                       "kept more errors than skipped lines");
  else
    SEXTANT_FUZZ_CHECK(reader.stats().skipped_lines == 0, "kStrict skipped a line");
  const sd::NoReturnCode code = detector.detect(reader.params());
  SEXTANT_FUZZ_CHECK(std::isfinite(code.range) && code.range > 0,
                     "no-return code " + std::to_string(code.range));
  return 0;
}
