#include "sextant/sim/waypoint_file.hpp"

#include <charconv>
#include <cmath>

#include "sextant/io/atomic_file.hpp"

namespace sextant::sim {

namespace {
bool next_number(std::string_view& s, double& v) {
  while (!s.empty() &&
         (s.front() == ' ' || s.front() == '\t' || s.front() == ',' || s.front() == '\r'))
    s.remove_prefix(1);
  if (s.empty()) return false;
  std::size_t len = 0;
  while (len < s.size() && s[len] != ' ' && s[len] != '\t' && s[len] != ',' && s[len] != '\r')
    ++len;
  std::string_view tok = s.substr(0, len);
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || ptr != tok.data() + tok.size() || !std::isfinite(v)) return false;
  s.remove_prefix(len);
  return true;
}
bool only_space(std::string_view s) {
  for (char c : s)
    if (c != ' ' && c != '\t' && c != '\r' && c != ',') return false;
  return true;
}
}  // namespace

std::string parse_waypoints(std::string_view text, std::string_view name,
                            std::vector<Eigen::Vector2d>& out) {
  std::vector<Eigen::Vector2d> pts;
  int line_no = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (only_space(line)) continue;
    double x = 0, y = 0;
    std::string_view rest = line;
    if (!next_number(rest, x) || !next_number(rest, y) || !only_space(rest))
      return std::string(name) + ":" + std::to_string(line_no) +
             ": expected 'x y' in metres, got '" + std::string(line) + "'";
    pts.emplace_back(x, y);
  }
  if (pts.size() < 2)
    return std::string(name) + ": needs at least 2 waypoints, found " + std::to_string(pts.size());
  out = std::move(pts);
  return "";
}

std::string read_waypoints(const std::filesystem::path& path, std::vector<Eigen::Vector2d>& out) {
  std::string text;
  if (std::string err = map_io::read_whole_file(path, text); !err.empty()) return err;
  return parse_waypoints(text, path.string(), out);
}

}  // namespace sextant::sim
