#include "sextant/pointcloud_log/cloud_sequence.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace sextant::pointcloud_log {

namespace fs = std::filesystem;

namespace {
std::string at(const std::string& file, std::size_t line, const std::string& what) {
  return file + ":" + std::to_string(line) + ": " + what;
}
// Tokens of a line with the '#' comment removed.
std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> t;
  for (std::string s; in >> s;) t.push_back(s);
  return t;
}
}  // namespace

std::string list_cloud_files(const std::string& folder, std::vector<std::string>& paths) {
  paths.clear();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return at(folder, 0, "not a directory");
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    std::string ext = it->path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".pcd" || ext == ".ply" || ext == ".vtk") paths.push_back(it->path().string());
  }
  if (ec) return at(folder, 0, "cannot list: " + ec.message());
  std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
    return fs::path(a).filename().string() < fs::path(b).filename().string();
  });
  if (paths.empty()) return at(folder, 0, "no .pcd, .ply or .vtk file");
  return "";
}

bool seconds_to_utime(const std::string& text, std::int64_t& utime) {
  std::size_t i = 0;
  bool neg = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) neg = text[i++] == '-';
  std::int64_t whole = 0, frac = 0;
  int digits = 0, frac_digits = 0;
  bool round_up = false;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++digits) {
    if (whole > 9'000'000'000'000LL) return false;  // would overflow once in microseconds
    whole = whole * 10 + (text[i] - '0');
  }
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++digits) {
      if (frac_digits < 6) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      } else if (frac_digits++ == 6) {
        round_up = text[i] >= '5';
      }
    }
  }
  if (digits == 0 || i != text.size()) return false;
  for (int k = std::min(frac_digits, 6); k < 6; ++k) frac *= 10;
  std::int64_t us = whole * 1'000'000 + frac + (round_up ? 1 : 0);
  utime = neg ? -us : us;
  return true;
}

std::string read_timestamps(const std::string& file, const std::vector<std::string>& paths,
                            std::vector<std::int64_t>& utimes) {
  std::ifstream in(file);
  if (!in) return at(file, 0, "cannot open");
  std::map<std::string, std::size_t> index;
  for (std::size_t k = 0; k < paths.size(); ++k) index[fs::path(paths[k]).filename().string()] = k;
  utimes.assign(paths.size(), 0);
  std::vector<bool> seen(paths.size(), false);
  std::size_t line_no = 0, ordered = 0, named = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t.size() > 2) return at(file, line_no, "want SECONDS or FILENAME SECONDS");
    std::int64_t us = 0;
    if (!seconds_to_utime(t.back(), us))
      return at(file, line_no, "'" + t.back() + "' is not a time in seconds");
    std::size_t k = 0;
    if (t.size() == 1) {
      k = ordered++;
      if (k >= paths.size())
        return at(file, line_no, "more times than clouds (" + std::to_string(paths.size()) + ")");
    } else {
      const auto it = index.find(t[0]);
      if (it == index.end())
        return at(file, line_no, "no cloud file named '" + t[0] + "' in the folder");
      k = it->second;
      ++named;
    }
    if (seen[k])
      return at(file, line_no, "second time for " + fs::path(paths[k]).filename().string());
    seen[k] = true;
    utimes[k] = us;
  }
  if (ordered > 0 && named > 0) return at(file, 0, "mixes SECONDS and FILENAME SECONDS lines");
  for (std::size_t k = 0; k < paths.size(); ++k)
    if (!seen[k]) return at(file, 0, "no time for " + fs::path(paths[k]).filename().string());
  for (std::size_t k = 1; k < paths.size(); ++k)
    if (utimes[k] <= utimes[k - 1])
      return at(file, 0,
                "times do not increase from " + fs::path(paths[k - 1]).filename().string() +
                    " to " + fs::path(paths[k]).filename().string());
  return "";
}

std::string read_tum_poses(const std::string& file, std::size_t expected,
                           std::vector<Pose3>& poses) {
  std::ifstream in(file);
  if (!in) return at(file, 0, "cannot open");
  poses.clear();
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t.size() != 8) return at(file, line_no, "want 8 fields: t x y z qx qy qz qw");
    double v[8];
    for (int i = 0; i < 8; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(t[static_cast<std::size_t>(i)].c_str(), &end);
      if (*end != '\0' || !std::isfinite(v[i]))
        return at(file, line_no, "field " + std::to_string(i + 1) + " is not a finite number");
    }
    Pose3 p;
    p.position = Eigen::Vector3d(v[1], v[2], v[3]);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) return at(file, line_no, "quaternion is not unit");
    p.orientation = q.normalized();
    poses.push_back(p);
  }
  if (poses.size() != expected)
    return at(file, 0,
              std::to_string(poses.size()) + " poses for " + std::to_string(expected) + " clouds");
  return "";
}

}  // namespace sextant::pointcloud_log
