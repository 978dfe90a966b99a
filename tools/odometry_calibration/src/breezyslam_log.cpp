#include "sextant/odometry_calibration/breezyslam_log.hpp"

#include <charconv>
#include <fstream>
#include <string_view>

namespace sextant::odometry_calibration {

namespace {
bool parse_int(std::string_view s, std::int64_t& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
}  // namespace

std::string read_breezyslam_log(const std::string& path, std::vector<BreezySlamRecord>& out) {
  out.clear();
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  std::string line;
  std::vector<std::string_view> tok;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    tok.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      if (j > i) tok.emplace_back(line.data() + i, j - i);
      i = j;
    }
    if (tok.empty()) continue;
    if (tok.size() < 24 + kBreezySlamBeams)
      return where + std::to_string(tok.size()) + " tokens, want at least " +
             std::to_string(24 + kBreezySlamBeams);
    // Only these tokens are used; the others (sonar, a decimal field) are not checked.
    auto get = [&](std::size_t k, std::int64_t& v) -> std::string {
      if (parse_int(tok[k], v)) return "";
      return where + "token " + std::to_string(k) + " is not an integer: '" + std::string(tok[k]) +
             "'";
    };
    BreezySlamRecord r;
    if (auto e = get(0, r.utime); !e.empty()) return e;
    if (auto e = get(2, r.left); !e.empty()) return e;
    if (auto e = get(3, r.right); !e.empty()) return e;
    if (!out.empty() && r.utime <= out.back().utime) return where + "timestamp not increasing";
    r.ranges.resize(kBreezySlamBeams);
    for (int b = 0; b < kBreezySlamBeams; ++b) {
      std::int64_t mm = 0;
      if (auto e = get(24 + static_cast<std::size_t>(b), mm); !e.empty()) return e;
      if (mm < 0) return where + "negative range in token " + std::to_string(24 + b);
      r.ranges[static_cast<std::size_t>(b)] = static_cast<float>(mm) * 1e-3f;
    }
    out.push_back(std::move(r));
  }
  if (out.empty()) return path + ": no records";
  return "";
}

}  // namespace sextant::odometry_calibration
