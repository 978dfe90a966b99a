#pragma once
// Small parsing helpers shared by the readers (private to pointcloud_io).
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace sextant::pointcloud_io {

inline void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

// How many elements to reserve for a header's count: never more than the file has bytes (every
// point takes at least one), so a corrupt count cannot ask for a huge allocation up front; a
// count the file cannot hold still fails when the points run out.
inline std::size_t reservable(const std::string& path, std::size_t count) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) return 0;
  return count < bytes ? count : static_cast<std::size_t>(bytes);
}

inline bool parse_size(const std::string& s, std::size_t& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end;
}

// Parses exactly out.size() whitespace-separated numbers (extra trailing ones are an error).
inline bool parse_doubles(const std::string& line, std::vector<double>& out, std::string& err) {
  const char* p = line.c_str();
  for (std::size_t i = 0; i < out.size(); ++i) {
    char* end = nullptr;
    out[i] = std::strtod(p, &end);
    if (end == p) {
      err = "value " + std::to_string(i + 1) + " is missing or not a number";
      return false;
    }
    p = end;
  }
  while (*p == ' ' || *p == '\t') ++p;
  if (*p != '\0') {
    err = "more values than expected";
    return false;
  }
  return true;
}

}  // namespace sextant::pointcloud_io
