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
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"
#include "sextant/datasets/line_source.hpp"
#include "sextant/datasets/read_policy.hpp"

namespace sextant::datasets {

// The range a log's laser writes when a beam has no return, found per log (NoReturnDetector).
// A reading >= `range` is not a hit (the laser_scan_t range_max rule).
struct NoReturnCode {
  enum class Source {
    kCarmenDefault,  // readings >= kCarmenNoReturnRange seen, or nothing else found: 81.8 m
    kPeak,           // a peak of readings at the top of the range, below 81.8 m
    kParam,          // a CARMEN PARAM (laser_front_laser_max_range, robot_front_laser_max)
    kOverride,       // given by the user (--no-return-range)
  };
  double range = kCarmenNoReturnRange;  // [m]; the float value of the code, as a double
  Source source = Source::kCarmenDefault;
  std::uint64_t readings = 0;       // positive finite readings looked at
  std::uint64_t peak_readings = 0;  // kPeak: readings in the dense bins of the top band
  double top = 0.0;                 // [m] largest reading below kCarmenNoReturnRange
  std::string param;                // the PARAM consulted (kParam), else ""
  // True when records must be rewritten: every source except kCarmenDefault.
  [[nodiscard]] bool changes_records() const noexcept { return source != Source::kCarmenDefault; }
  // One line for users, e.g. "no-return code 32.77 m (peak: 1203 of 72000 readings in the top
  // 0.25 m)".
  [[nodiscard]] std::string describe() const;
};

// Finds a log's no-return code from its readings and PARAM lines. Rules, in order:
//  1. an override wins;
//  2. any reading >= kCarmenNoReturnRange (SICK's 81.83 / 81.91 m): the CARMEN default 81.8 m;
//  3. a peak at the top of the range: the readings within kPeakBand of the largest reading are
//     at least kPeakMinReadings and their density (per metre) is at least kPeakDensityRatio
//     times the density of the kPeakBelow metres under that band; the code is the smallest
//     reading of the band's dense 1 cm bins (>= 3 readings and >= kPeakDensityRatio times the
//     mean bin below the band), so lasers that write 32.77, 50.0 or 51.0-51.16 m are found and a
//     real reading inside the band is not taken for the code;
//  4. PARAM laser_front_laser_max_range or robot_front_laser_max in (0, 81.8): that value;
//  5. otherwise the default 81.8 m.
// Readings below 81.8 m are binned at 1 cm (fixed memory, allocated at construction).
// What it cannot tell: a code that is not the largest value in the log (a laser writing both
// 32.77 and 81.91), or a peak thinner than kPeakMinReadings.
class NoReturnDetector {
 public:
  static constexpr double kBin = 0.01;       // [m]
  static constexpr double kPeakBand = 0.25;  // [m]
  static constexpr double kPeakBelow = 2.0;  // [m]
  static constexpr double kPeakDensityRatio = 10.0;
  static constexpr std::uint64_t kPeakMinReadings = 20;

  NoReturnDetector();
  void add(const LaserScanRecord& scan);
  [[nodiscard]] NoReturnCode detect(const std::map<std::string, std::string>& params,
                                    std::optional<double> override_range = std::nullopt) const;

 private:
  std::vector<std::uint64_t> counts_;  // per 1 cm bin below kCarmenNoReturnRange
  std::vector<float> smallest_;        // smallest reading per bin
  std::uint64_t readings_ = 0;
  std::uint64_t at_default_ = 0;  // readings >= kCarmenNoReturnRange
};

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
  [[nodiscard]] const std::map<std::string, std::string>& params() const noexcept {
    return params_;
  }
  // A numeric PARAM seen so far, e.g. param_number("robot_frontlaser_offset") -> -0.04.
  [[nodiscard]] std::optional<double> param_number(const std::string& name) const;

  // From now on, laser records carry this no-return code as max_range (FLASER/RLASER: the
  // value; ROBOTLASER: the smaller of it and the line's max_range field). The value is rounded
  // to float, the precision of the readings. nullopt (the default) keeps the log's values.
  void set_no_return_range(std::optional<double> range);

 private:
  bool decode(std::string_view line, CarmenRecord& out, std::string& why);
  void fail_line(const std::string& why);

  LineSource lines_;
  ReadPolicy policy_;
  ReadError error_;
  ReadStats stats_;
  std::map<std::string, std::string> params_;
  std::vector<std::string_view> tokens_;  // reused per line
  std::optional<double> no_return_range_;
};

// Convenience: the whole log in memory, split by kind (file order kept inside each vector).
struct CarmenLog {
  std::vector<LaserScanRecord> front_scans;   // FLASER and ROBOTLASER1
  std::vector<std::size_t> front_lines;       // 1-based line of each front scan in the file
  std::vector<LaserScanRecord> rear_scans;    // RLASER and ROBOTLASER2
  std::vector<OdometryRecord> odometry;       // ODOM
  std::map<std::string, std::string> params;  // PARAM name -> value
  ReadStats stats;
  NoReturnCode no_return;  // detected over the whole log and applied to every scan's max_range
};

// Reads all of `path`. Returns "" on success, else the error ("file:line: what"); in
// kLenient mode a fatal stream error still returns the error but `log` holds what was read.
// The no-return code is detected over the log (NoReturnDetector, or `no_return_range` when
// given) and written into each scan's max_range when it is not the CARMEN default.
[[nodiscard]] std::string read_carmen_log(const std::string& path, CarmenLog& log,
                                          ReadPolicy policy = ReadPolicy::kStrict,
                                          std::optional<double> no_return_range = std::nullopt);

// What is wrong with the stamps of `scans` (file order), "" when nothing: every stamp 0, or
// most stamps equal to the previous scan's (a log printed with too few significant digits,
// e.g. "1.01893e+09", which steps by 10,000 s). Names `path` and the first line concerned
// (`lines[i]` is the line of scans[i]; may be empty).
[[nodiscard]] std::string scan_stamp_problem(const std::vector<LaserScanRecord>& scans,
                                             const std::vector<std::size_t>& lines,
                                             const std::string& path);

// Applies a code to one scan as CarmenReader::set_no_return_range does.
void apply_no_return_range(double range, LaserScanRecord& scan);

}  // namespace sextant::datasets
