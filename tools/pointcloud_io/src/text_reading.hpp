#pragma once
// Small parsing helpers shared by the readers (private to pointcloud_io).
#include <charconv>
#include <cstdlib>
#include <string>
#include <vector>

namespace sextant::pointcloud_io {

inline void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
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
