// Legacy VTK (ascii): "# vtk DataFile Version x", a title line, ASCII, DATASET <type>, then a
// "POINTS n <type>" section with 3n numbers spread over any number of lines. Other sections
// (VERTICES, POINT_DATA...) are ignored.
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "text_reading.hpp"

namespace sextant::pointcloud_io {

std::string read_vtk(const std::string& path, PointCloud& out) {
  out = PointCloud{};
  std::ifstream in(path);
  if (!in) return path + ":0: cannot open";
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& what) {
    out = PointCloud{};
    return path + ":" + std::to_string(line_no) + ": " + what;
  };
  auto next = [&]() {
    if (!std::getline(in, line)) return false;
    ++line_no;
    strip_cr(line);
    return true;
  };
  if (!next() || line.rfind("# vtk DataFile", 0) != 0)
    return fail("not a legacy VTK file (no '# vtk DataFile' line)");
  if (!next()) return fail("missing title line");
  if (!next()) return fail("missing ASCII/BINARY line");
  if (line != "ASCII") return fail("'" + line + "' is not supported (ASCII only)");
  while (next()) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key != "POINTS") continue;
    std::string count;
    ls >> count;
    std::size_t n = 0;
    if (!parse_size(count, n))
      return fail("POINTS count '" + count + "' is not a non-negative integer");
    out.points.reserve(reservable(path, n));
    double xyz[3];
    std::size_t k = 0;
    while (out.points.size() < n) {
      if (!next())
        return fail("file ends after " + std::to_string(out.points.size()) + " of " +
                    std::to_string(n) + " points");
      const char* p = line.c_str();
      while (true) {
        while (*p == ' ' || *p == '\t') ++p;
        if (*p == '\0') break;
        char* end = nullptr;
        const double v = std::strtod(p, &end);
        if (end == p) return fail(std::string("not a number: ") + std::string(p).substr(0, 20));
        p = end;
        xyz[k++] = v;
        if (k == 3) {
          out.points.emplace_back(xyz[0], xyz[1], xyz[2]);
          k = 0;
          if (out.points.size() == n) break;
        }
      }
    }
    return "";
  }
  return fail("no POINTS section");
}

std::string read_point_cloud(const std::string& path, PointCloud& out) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "pcd") return read_pcd(path, out);
  if (ext == "ply") return read_ply(path, out);
  if (ext == "vtk") return read_vtk(path, out);
  out = PointCloud{};
  return path + ":0: unknown extension '" + ext + "' (expected .pcd, .ply or .vtk)";
}

}  // namespace sextant::pointcloud_io
