#include "peer_exchange.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

namespace sextant::icp_tools {

namespace {

template <typename T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

// Next whitespace-separated token of `line` from `pos`; empty at the end.
std::string_view token(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
  const std::size_t start = pos;
  while (pos < line.size() && line[pos] != ' ' && line[pos] != '\t' && line[pos] != '\r') ++pos;
  return line.substr(start, pos - start);
}

template <typename T>
bool parse(std::string_view s, T& v) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

void write_scan_file_header(std::ostream& out) {
  out.write(kScanFileMagic, sizeof(kScanFileMagic));
}

void write_scan_record(std::ostream& out, std::uint64_t raw_index, double stamp,
                       const Eigen::Isometry2d& laser_pose,
                       std::span<const Eigen::Vector2d> points) {
  put(out, raw_index);
  put(out, stamp);
  put(out, laser_pose.translation().x());
  put(out, laser_pose.translation().y());
  put(out, std::atan2(laser_pose.linear()(1, 0), laser_pose.linear()(0, 0)));
  put(out, static_cast<std::uint64_t>(points.size()));
  for (const auto& p : points) {
    put(out, p.x());
    put(out, p.y());
  }
}

std::string read_pose_table(const std::string& path, std::size_t n,
                            std::vector<Eigen::Isometry2d>& out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  out.assign(n, Eigen::Isometry2d::Identity());
  std::vector<char> seen(n, 0);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    std::size_t pos = 0;
    const std::string_view first = token(line, pos);
    if (first.empty() || first[0] == '#') continue;
    std::uint64_t index = 0;
    if (!parse(first, index))
      return where + "raw_index '" + std::string(first) + "' is not a non-negative integer";
    if (index >= n)
      return where + "raw_index " + std::to_string(index) + " is not below the scan count " +
             std::to_string(n);
    if (seen[index] != 0) return where + "raw_index " + std::to_string(index) + " appears twice";
    double v[3];
    const char* names[3] = {"x", "y", "theta"};
    for (int c = 0; c < 3; ++c) {
      const std::string_view t = token(line, pos);
      if (!parse(t, v[c]) || !std::isfinite(v[c]))
        return where + names[c] +
               (t.empty() ? std::string(" missing")
                          : " '" + std::string(t) + "' is not a finite number");
    }
    if (!token(line, pos).empty()) return where + "more than 4 fields (raw_index x y theta)";
    seen[index] = 1;
    Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
    t.linear() = Eigen::Rotation2Dd(v[2]).toRotationMatrix();
    t.translation() = Eigen::Vector2d(v[0], v[1]);
    out[index] = t;
  }
  if (in.bad()) return path + ": read error";
  for (std::size_t k = 0; k < n; ++k)
    if (seen[k] == 0)
      return path + ": no pose for raw_index " + std::to_string(k) + " (need every index below " +
             std::to_string(n) + ")";
  return "";
}

}  // namespace sextant::icp_tools
