#pragma once
// Reads a CARMEN log (.clf / .log; plain, .gz or .bz2, streamed) record by record.
//
//   sextant::datasets::CarmenReader reader("../shared/data/radish/intel.clf.bz2");
//   sextant::datasets::CarmenRecord rec;
//   while (reader.next(rec)) {
//     if (rec.type == sextant::datasets::RecordType::kLaser) use(rec.laser);
//   }
//   if (!reader.error().empty()) fail(reader.error().to_string());  // "file:line: what"
//
// Decoded: FLASER, RLASER, ODOM, ROBOTLASER1, ROBOTLASER2, PARAM (formats in carmen_records.hpp).
// Validation per line: exact field count for the declared beam count (so a truncated line or a
// wrong beam count is caught), every numeric field parsed completely (std::from_chars), no
// NaN/inf anywhere, only printable ASCII / tab. Policy in read_policy.hpp.
// Records come in file order. CARMEN logs interleave processes, so ipc timestamps are not
// monotonic in file order (intel: up to 0.9 s backwards); sort if you need time order.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"
#include "sextant/datasets/line_source.hpp"
#include "sextant/datasets/read_policy.hpp"

namespace sextant::datasets {

class CarmenReader {
 public:
  explicit CarmenReader(std::string path, ReadPolicy policy = ReadPolicy::kStrict);

  // Fills `out` with the next decoded record. Returns false at the end of the log or when
  // reading stopped on an error (then error() is non-empty). Never throws on bad data.
  [[nodiscard]] bool next(CarmenRecord& out);

  [[nodiscard]] const ReadError& error() const noexcept { return error_; }
  [[nodiscard]] const ReadStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const std::string& path() const noexcept { return lines_.path(); }

  // Every PARAM seen so far, name -> raw value (the last one wins).
  [[nodiscard]] const std::map<std::string, std::string>& params() const noexcept { return params_; }
  // A numeric PARAM seen so far, e.g. param_number("robot_frontlaser_offset") -> -0.04.
  [[nodiscard]] std::optional<double> param_number(const std::string& name) const;

 private:
  bool decode(std::string_view line, CarmenRecord& out, std::string& why);
  void fail_line(const std::string& why);

  LineSource lines_;
  ReadPolicy policy_;
  ReadError error_;
  ReadStats stats_;
  std::map<std::string, std::string> params_;
  std::vector<std::string_view> tokens_;  // reused per line
};

// Convenience: the whole log in memory, split by kind (file order kept inside each vector).
struct CarmenLog {
  std::vector<LaserScanRecord> front_scans;   // FLASER and ROBOTLASER1
  std::vector<LaserScanRecord> rear_scans;    // RLASER and ROBOTLASER2
  std::vector<OdometryRecord> odometry;       // ODOM
  std::map<std::string, std::string> params;  // PARAM name -> value
  ReadStats stats;
};

// Reads all of `path`. Returns "" on success, else the error ("file:line: what"); in
// kLenient mode a fatal stream error still returns the error but `log` holds what was read.
[[nodiscard]] std::string read_carmen_log(const std::string& path, CarmenLog& log,
                                          ReadPolicy policy = ReadPolicy::kStrict);

}  // namespace sextant::datasets
