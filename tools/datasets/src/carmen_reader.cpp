#include "sextant/datasets/carmen_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sextant/datasets/decimal_time.hpp"

namespace sextant::datasets {
namespace {

// A bound on the declared beam count so a garbled count cannot make us reserve gigabytes;
// the densest real 2D lidars give a few thousand beams per sweep.
constexpr long kMaxBeams = 100000;

bool is_type_name(std::string_view t) {
  if (t.empty()) return false;
  for (char c : t) {
    bool ok = (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return t[0] >= 'A' && t[0] <= 'Z';
}

// Splits on spaces/tabs; rejects control and non-ASCII bytes (binary garbage).
bool tokenize(std::string_view line, std::vector<std::string_view>& tokens, std::string& why) {
  tokens.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  for (std::size_t k = 0; k < n; ++k) {
    auto c = static_cast<unsigned char>(line[k]);
    if ((c < 0x20 && c != '\t') || c >= 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02x", c);
      why = std::string("non-text byte ") + hex + " at column " + std::to_string(k + 1);
      return false;
    }
  }
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t start = i;
    while (i < n && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return true;
}

std::string quoted(std::string_view t) {
  constexpr std::size_t kMax = 24;
  std::string s(t.substr(0, kMax));
  if (t.size() > kMax) s += "...";
  return "'" + s + "'";
}

template <typename T>
bool parse_number(std::string_view t, T& value, std::size_t field, const char* what,
                  std::string& why) {
  const char* first = t.data();
  const char* last = t.data() + t.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last) {
    why = "field " + std::to_string(field + 1) + " (" + what + "): not a number " + quoted(t);
    return false;
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) {
      why = "field " + std::to_string(field + 1) + " (" + what + "): non-finite value " + quoted(t);
      return false;
    }
  }
  return true;
}

bool parse_count(std::string_view t, long& value, std::size_t field, const char* what,
                 std::string& why) {
  if (!parse_number(t, value, field, what, why)) return false;
  if (value < 0 || value > kMaxBeams) {
    why = "field " + std::to_string(field + 1) + " (" + what + "): count " + std::string(t) +
          " outside [0, " + std::to_string(kMaxBeams) + "]";
    return false;
  }
  return true;
}

// `layout` describes the expected shape; it is only turned into a string on failure so the
// steady-state path does not allocate. beams / remissions < 0 are left out of the message.
bool expect_fields(const std::vector<std::string_view>& tok, std::size_t expected,
                   const char* layout, long beams, long remissions, std::string& why) {
  if (tok.size() == expected) return true;
  why = std::string(tok.size() < expected ? "truncated line or wrong beam count"
                                          : "too many fields or wrong beam count") +
        ": " + std::string(tok[0]);
  if (*layout != '\0') why += std::string(" ") + layout;
  if (beams >= 0) why += " with " + std::to_string(beams) + " beams";
  if (remissions >= 0) why += " and " + std::to_string(remissions) + " remissions";
  why += " needs " + std::to_string(expected) + " fields, found " + std::to_string(tok.size());
  return false;
}

bool parse_pose(const std::vector<std::string_view>& tok, std::size_t at, Pose2& pose,
                const char* what, std::string& why) {
  return parse_number(tok[at], pose.x, at, what, why) &&
         parse_number(tok[at + 1], pose.y, at + 1, what, why) &&
         parse_number(tok[at + 2], pose.theta, at + 2, what, why);
}

// Some corrected logs write times like "1.08499e-42": exponent notation is accepted through the
// double (llround(t * 1e6)); the exact decimal path above is used whenever it applies.
bool scientific_seconds_to_utime(std::string_view text, double seconds, std::int64_t& utime) {
  if (text.find_first_of("eE") == std::string_view::npos) return false;
  if (!(std::abs(seconds) < 9.0e12)) return false;  // keeps seconds * 1e6 inside int64
  utime = std::llround(seconds * 1e6);
  return true;
}

// The trailing "ipc_timestamp hostname logger_timestamp" starting at tok[at].
bool parse_stamp(const std::vector<std::string_view>& tok, std::size_t at, CarmenStamp& stamp,
                 std::string& why) {
  if (!parse_number(tok[at], stamp.ipc_timestamp, at, "ipc_timestamp", why)) return false;
  if (!seconds_text_to_utime(tok[at], stamp.utime) &&
      !scientific_seconds_to_utime(tok[at], stamp.ipc_timestamp, stamp.utime)) {
    why = "field " + std::to_string(at + 1) + " (ipc_timestamp): not a decimal time " +
          quoted(tok[at]);
    return false;
  }
  stamp.hostname.assign(tok[at + 1]);
  return parse_number(tok[at + 2], stamp.logger_timestamp, at + 2, "logger_timestamp", why);
}

bool parse_ranges(const std::vector<std::string_view>& tok, std::size_t at, std::size_t n,
                  std::vector<float>& out, const char* what, std::string& why) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!parse_number(tok[at + i], out[i], at + i, what, why)) return false;
  }
  return true;
}

bool decode_flaser(const std::vector<std::string_view>& tok, LaserScanRecord& s, LaserSource source,
                   std::string& why) {
  long n = 0;
  if (tok.size() < 2) return expect_fields(tok, 2, "(no beam count)", -1, -1, why);
  if (!parse_count(tok[1], n, 1, "num_readings", why)) return false;
  const auto nb = static_cast<std::size_t>(n);
  if (!expect_fields(tok, 2 + nb + 9, "", n, -1, why)) return false;
  if (!parse_ranges(tok, 2, nb, s.ranges, "range", why)) return false;
  if (!parse_pose(tok, 2 + nb, s.laser_pose, "laser pose", why)) return false;
  if (!parse_pose(tok, 5 + nb, s.robot_pose, "odom pose", why)) return false;
  if (!parse_stamp(tok, 8 + nb, s.stamp, why)) return false;
  s.source = source;
  s.laser_type = 0;
  // MANIFEST.md: beams evenly over 180 deg starting at -90 deg. Even n: n bins of pi/n
  // (180 -> 1 deg, last beam +89 deg); odd n (181, 361): both ends included, pi/(n-1).
  s.angle_min = -std::numbers::pi / 2.0;
  s.angle_increment =
      n <= 1 ? 0.0 : (n % 2 == 0 ? std::numbers::pi / n : std::numbers::pi / (n - 1));
  s.fov = std::numbers::pi;
  s.max_range = kCarmenNoReturnRange;
  s.accuracy = 0.0;
  s.remission_mode = 0;
  s.remissions.clear();
  s.tv = s.rv = s.forward_safety = s.side_safety = s.turn_axis = 0.0;
  return true;
}

bool decode_robotlaser(const std::vector<std::string_view>& tok, LaserScanRecord& s,
                       LaserSource source, std::string& why) {
  if (tok.size() < 10) return expect_fields(tok, 10, "(header)", -1, -1, why);
  long type = 0, remission_mode = 0, n = 0, nrem = 0;
  if (!parse_number(tok[1], type, 1, "laser_type", why) ||
      !parse_number(tok[2], s.angle_min, 2, "start_angle", why) ||
      !parse_number(tok[3], s.fov, 3, "fov", why) ||
      !parse_number(tok[4], s.angle_increment, 4, "angular_res", why) ||
      !parse_number(tok[5], s.max_range, 5, "max_range", why) ||
      !parse_number(tok[6], s.accuracy, 6, "accuracy", why) ||
      !parse_number(tok[7], remission_mode, 7, "remission_mode", why) ||
      !parse_count(tok[8], n, 8, "num_readings", why)) {
    return false;
  }
  const auto nb = static_cast<std::size_t>(n);
  if (tok.size() < 10 + nb) return expect_fields(tok, 10 + nb + 14, "", n, -1, why);
  if (!parse_count(tok[9 + nb], nrem, 9 + nb, "num_remissions", why)) return false;
  const auto nr = static_cast<std::size_t>(nrem);
  if (!expect_fields(tok, 10 + nb + nr + 14, "", n, nrem, why)) {
    return false;
  }
  if (!parse_ranges(tok, 9, nb, s.ranges, "range", why)) return false;
  if (!parse_ranges(tok, 10 + nb, nr, s.remissions, "remission", why)) return false;
  std::size_t at = 10 + nb + nr;
  if (!parse_pose(tok, at, s.laser_pose, "laser pose", why) ||
      !parse_pose(tok, at + 3, s.robot_pose, "robot pose", why) ||
      !parse_number(tok[at + 6], s.tv, at + 6, "tv", why) ||
      !parse_number(tok[at + 7], s.rv, at + 7, "rv", why) ||
      !parse_number(tok[at + 8], s.forward_safety, at + 8, "forward_safety", why) ||
      !parse_number(tok[at + 9], s.side_safety, at + 9, "side_safety", why) ||
      !parse_number(tok[at + 10], s.turn_axis, at + 10, "turn_axis", why) ||
      !parse_stamp(tok, at + 11, s.stamp, why)) {
    return false;
  }
  s.source = source;
  s.laser_type = static_cast<int>(type);
  s.remission_mode = static_cast<int>(remission_mode);
  return true;
}

bool decode_odom(const std::vector<std::string_view>& tok, OdometryRecord& o, std::string& why) {
  if (!expect_fields(tok, 10, "(x y theta tv rv accel + stamp)", -1, -1, why)) return false;
  return parse_pose(tok, 1, o.pose, "pose", why) && parse_number(tok[4], o.tv, 4, "tv", why) &&
         parse_number(tok[5], o.rv, 5, "rv", why) &&
         parse_number(tok[6], o.accel, 6, "accel", why) && parse_stamp(tok, 7, o.stamp, why);
}

bool decode_param(const std::vector<std::string_view>& tok, ParamRecord& p, std::string& why) {
  // "PARAM name value" [+ "hostname logger_timestamp" (intel) | + full stamp].
  if (tok.size() < 3 || tok.size() == 4) {
    why = "PARAM needs name, value and an optional stamp; found " + std::to_string(tok.size()) +
          " fields";
    return false;
  }
  p.name.assign(tok[1]);
  p.has_stamp = false;
  p.stamp = CarmenStamp{};
  std::size_t value_end = tok.size();
  if (tok.size() == 5) {
    p.stamp.hostname.assign(tok[3]);
    if (!parse_number(tok[4], p.stamp.logger_timestamp, 4, "logger_timestamp", why)) return false;
    value_end = 3;
  } else if (tok.size() >= 6) {
    if (!parse_stamp(tok, tok.size() - 3, p.stamp, why)) return false;
    p.has_stamp = true;
    value_end = tok.size() - 3;
  }
  p.value.clear();
  for (std::size_t i = 2; i < value_end; ++i) {
    if (i > 2) p.value += ' ';
    p.value.append(tok[i]);
  }
  return true;
}

double to_float_precision(double v) { return static_cast<double>(static_cast<float>(v)); }

}  // namespace

std::string NoReturnCode::describe() const {
  char buf[256];
  switch (source) {
    case Source::kOverride:
      std::snprintf(buf, sizeof(buf), "no-return code %.2f m (--no-return-range)", range);
      break;
    case Source::kPeak:
      std::snprintf(buf, sizeof(buf),
                    "no-return code %.2f m (peak at the top of the range: %llu of %llu readings in "
                    "[%.2f, %.2f] m)",
                    range, static_cast<unsigned long long>(peak_readings),
                    static_cast<unsigned long long>(readings), range, top);
      break;
    case Source::kParam:
      std::snprintf(buf, sizeof(buf),
                    "no-return code %.2f m (PARAM %s; no peak at the top of the range)", range,
                    param.c_str());
      break;
    case Source::kCarmenDefault:
    default:
      std::snprintf(buf, sizeof(buf),
                    "no-return code %.1f m (CARMEN default: readings >= %.1f m are no return)",
                    range, kCarmenNoReturnRange);
      break;
  }
  return buf;
}

NoReturnDetector::NoReturnDetector()
    : counts_(static_cast<std::size_t>(std::ceil(kCarmenNoReturnRange / kBin)) + 1, 0),
      smallest_(counts_.size(), 0.0f) {}

void NoReturnDetector::add(const LaserScanRecord& scan) {
  for (const float r : scan.ranges) {
    if (!(r > 0.0f) || !std::isfinite(r)) continue;
    ++readings_;
    if (static_cast<double>(r) >= kCarmenNoReturnRange) {
      ++at_default_;
      continue;
    }
    const auto bin =
        std::min(static_cast<std::size_t>(static_cast<double>(r) / kBin), counts_.size() - 1);
    if (counts_[bin] == 0 || r < smallest_[bin]) smallest_[bin] = r;
    ++counts_[bin];
  }
}

NoReturnCode NoReturnDetector::detect(const std::map<std::string, std::string>& params,
                                      std::optional<double> override_range) const {
  NoReturnCode c;
  c.readings = readings_;
  std::size_t top_bin = counts_.size();
  for (std::size_t b = counts_.size(); b-- > 0;) {
    if (counts_[b] > 0) {
      top_bin = b;
      break;
    }
  }
  // The largest reading below 81.8 m lies in top_bin; bins are not sorted inside, so the band
  // is measured in whole bins from the top bin's upper edge.
  if (top_bin < counts_.size()) c.top = (static_cast<double>(top_bin) + 1.0) * kBin;
  if (override_range) {
    c.range = to_float_precision(*override_range);
    c.source = NoReturnCode::Source::kOverride;
    return c;
  }
  if (at_default_ > 0) return c;
  if (top_bin < counts_.size()) {
    const auto band_bins = static_cast<std::size_t>(std::lround(kPeakBand / kBin));
    const auto below_bins = static_cast<std::size_t>(std::lround(kPeakBelow / kBin));
    std::uint64_t band = 0, below = 0;
    for (std::size_t k = 0; k < band_bins && k <= top_bin; ++k) band += counts_[top_bin - k];
    for (std::size_t k = band_bins; k < band_bins + below_bins && k <= top_bin; ++k)
      below += counts_[top_bin - k];
    const double band_density = static_cast<double>(band) / kPeakBand;
    const double below_density = static_cast<double>(below) / kPeakBelow;
    // The code is the smallest reading of the band's dense bins: a bin counts when it holds at
    // least kPeakDensityRatio times the mean count of a bin below the band (and 3 readings),
    // so a real reading that happens to fall inside the band is not taken for the code.
    const double dense = std::max(3.0, kPeakDensityRatio * below_density * kBin);
    std::uint64_t in_dense = 0;
    float smallest = 0.0f;
    for (std::size_t k = 0; k < band_bins && k <= top_bin; ++k) {
      const std::size_t b = top_bin - k;
      if (static_cast<double>(counts_[b]) < dense) continue;
      in_dense += counts_[b];
      smallest = smallest_[b];
    }
    if (in_dense >= kPeakMinReadings && band_density >= kPeakDensityRatio * below_density) {
      band = in_dense;
      c.range = static_cast<double>(smallest);
      c.source = NoReturnCode::Source::kPeak;
      c.peak_readings = band;
      return c;
    }
  }
  for (const char* name : {"laser_front_laser_max_range", "robot_front_laser_max"}) {
    const auto it = params.find(name);
    if (it == params.end()) continue;
    double v = 0.0;
    const std::string& t = it->second;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size() || !(v > 0.0) ||
        !(v < kCarmenNoReturnRange))
      continue;
    c.range = to_float_precision(v);
    c.source = NoReturnCode::Source::kParam;
    c.param = name;
    return c;
  }
  return c;
}

std::string scan_stamp_problem(const std::vector<LaserScanRecord>& scans,
                               const std::vector<std::size_t>& lines, const std::string& path) {
  if (scans.size() < 2) return "";
  auto where = [&](std::size_t i) {
    return i < lines.size() ? path + ":" + std::to_string(lines[i])
                            : path + " (scan " + std::to_string(i + 1) + ")";
  };
  std::size_t zero = 0, repeated = 0, first_repeat = scans.size();
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (scans[i].stamp.utime == 0) ++zero;
    if (i > 0 && scans[i].stamp.utime == scans[i - 1].stamp.utime) {
      ++repeated;
      if (first_repeat == scans.size()) first_repeat = i;
    }
  }
  const std::string n = std::to_string(scans.size());
  if (zero == scans.size())
    return where(0) + ": every scan stamp is 0 (" + n + " scans): the log has no times";
  if (2 * repeated > scans.size()) {
    char text[64];
    std::snprintf(text, sizeof(text), "%.9g", scans[first_repeat].stamp.ipc_timestamp);
    return where(first_repeat) + ": " + std::to_string(repeated) + " of " + n +
           " scan stamps equal the previous scan's (first: " + text +
           " s): the stamps were written with too few significant digits";
  }
  return "";
}

void apply_no_return_range(double range, LaserScanRecord& scan) {
  const double r = to_float_precision(range);
  const bool robot_laser =
      scan.source == LaserSource::kRobotLaser || scan.source == LaserSource::kRobotLaserRear;
  scan.max_range = robot_laser ? std::min(scan.max_range, r) : r;
}

void CarmenReader::set_no_return_range(std::optional<double> range) { no_return_range_ = range; }

CarmenReader::CarmenReader(std::string path, ReadPolicy policy)
    : lines_(std::move(path)), policy_(policy) {
  error_ = lines_.error();
  tokens_.reserve(512);
}

std::optional<double> CarmenReader::param_number(const std::string& name) const {
  auto it = params_.find(name);
  if (it == params_.end()) return std::nullopt;
  double v = 0.0;
  const std::string& s = it->second;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

void CarmenReader::fail_line(const std::string& why) {
  ReadError e{lines_.path(), lines_.line_number(), why};
  if (policy_ == ReadPolicy::kStrict) {
    error_ = std::move(e);
    return;
  }
  ++stats_.skipped_lines;
  if (stats_.first_errors.size() < ReadStats::kMaxKeptErrors)
    stats_.first_errors.push_back(std::move(e));
}

bool CarmenReader::decode(std::string_view line, CarmenRecord& out, std::string& why) {
  if (!tokenize(line, tokens_, why)) return false;
  const std::string_view type = tokens_[0];
  if (type == "FLASER" || type == "RLASER") {
    out.type = RecordType::kLaser;
    if (!decode_flaser(tokens_, out.laser,
                       type == "FLASER" ? LaserSource::kFront : LaserSource::kRear, why)) {
      return false;
    }
    if (no_return_range_) apply_no_return_range(*no_return_range_, out.laser);
    return true;
  }
  if (type == "ROBOTLASER1" || type == "ROBOTLASER2") {
    out.type = RecordType::kLaser;
    if (!decode_robotlaser(
            tokens_, out.laser,
            type == "ROBOTLASER1" ? LaserSource::kRobotLaser : LaserSource::kRobotLaserRear, why)) {
      return false;
    }
    if (no_return_range_) apply_no_return_range(*no_return_range_, out.laser);
    return true;
  }
  if (type == "ODOM") {
    out.type = RecordType::kOdometry;
    return decode_odom(tokens_, out.odometry, why);
  }
  if (type == "PARAM") {
    out.type = RecordType::kParam;
    if (!decode_param(tokens_, out.param, why)) return false;
    params_[out.param.name] = out.param.value;
    return true;
  }
  why = is_type_name(type) ? "" : "unrecognised line (first field " + quoted(type) + ")";
  return false;
}

bool CarmenReader::next(CarmenRecord& out) {
  if (!error_.empty()) return false;
  std::string_view line;
  std::string why;
  while (lines_.next_line(line)) {
    ++stats_.lines;
    std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') {
      ++stats_.comment_lines;
      continue;
    }
    why.clear();
    if (decode(line.substr(first), out, why)) {
      out.line = lines_.line_number();
      ++stats_.records;
      return true;
    }
    if (why.empty()) {  // a well-formed line of a type we do not decode
      ++stats_.unknown_lines;
      continue;
    }
    fail_line(why);
    if (!error_.empty()) return false;
  }
  if (!lines_.error().empty()) error_ = lines_.error();
  return false;
}

std::string read_carmen_log(const std::string& path, CarmenLog& log, ReadPolicy policy,
                            std::optional<double> no_return_range) {
  CarmenReader reader(path, policy);
  CarmenRecord rec;
  NoReturnDetector detector;
  while (reader.next(rec)) {
    if (rec.type == RecordType::kLaser) {
      detector.add(rec.laser);
      bool rear = rec.laser.source == LaserSource::kRear ||
                  rec.laser.source == LaserSource::kRobotLaserRear;
      (rear ? log.rear_scans : log.front_scans).push_back(rec.laser);
      if (!rear) log.front_lines.push_back(rec.line);
    } else if (rec.type == RecordType::kOdometry) {
      log.odometry.push_back(rec.odometry);
    }
  }
  log.params = reader.params();
  log.stats = reader.stats();
  log.no_return = detector.detect(log.params, no_return_range);
  if (log.no_return.changes_records()) {
    for (auto* scans : {&log.front_scans, &log.rear_scans}) {
      for (LaserScanRecord& s : *scans) apply_no_return_range(log.no_return.range, s);
    }
  }
  return reader.error().to_string();
}

}  // namespace sextant::datasets
