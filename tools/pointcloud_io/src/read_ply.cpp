// PLY (ascii 1.0): header with elements and their properties, then one line per element
// item in header order. Only the vertex element's x, y, z (and nx, ny, nz, intensity) are kept.
#include <fstream>
#include <sstream>

#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "text_reading.hpp"

namespace sextant::pointcloud_io {

std::string read_ply(const std::string& path, PointCloud& out) {
  out = PointCloud{};
  std::ifstream in(path);
  if (!in) return path + ":0: cannot open";
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& what) {
    out = PointCloud{};
    return path + ":" + std::to_string(line_no) + ": " + what;
  };
  struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<std::string> properties;
    bool has_list = false;
  };
  std::vector<Element> elements;
  bool ended = false;
  while (std::getline(in, line)) {
    ++line_no;
    strip_cr(line);
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (line_no == 1) {
      if (key != "ply") return fail("not a PLY file (first line is not 'ply')");
      continue;
    }
    if (key == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "ascii") return fail("format " + fmt + " is not supported (ascii only)");
    } else if (key == "comment" || key == "obj_info" || key.empty()) {
      continue;
    } else if (key == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      if (!parse_size(count, e.count))
        return fail("element count '" + count + "' is not a non-negative integer");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) return fail("property before any element");
      std::string type, name;
      ls >> type;
      if (type == "list") {
        elements.back().has_list = true;
        std::string a, b;
        ls >> a >> b >> name;
      } else {
        ls >> name;
      }
      elements.back().properties.push_back(name);
    } else if (key == "end_header") {
      ended = true;
      break;
    } else {
      return fail("unknown header keyword '" + key + "'");
    }
  }
  if (!ended) return fail("no end_header");
  for (const auto& e : elements) {
    if (e.name != "vertex") {
      // Items of other elements (faces...) before the vertices: skip their lines.
      for (std::size_t i = 0; i < e.count; ++i) {
        if (!std::getline(in, line)) return fail("file ends inside element " + e.name);
        ++line_no;
      }
      continue;
    }
    if (e.has_list) return fail("list properties in the vertex element are not supported");
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ii = -1;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const auto& n = e.properties[i];
      const int k = static_cast<int>(i);
      if (n == "x") ix = k;
      if (n == "y") iy = k;
      if (n == "z") iz = k;
      if (n == "nx") inx = k;
      if (n == "ny") iny = k;
      if (n == "nz") inz = k;
      if (n == "intensity") ii = k;
    }
    if (ix < 0 || iy < 0 || iz < 0) return fail("vertex element lacks x, y or z");
    const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
    std::vector<double> row(e.properties.size());
    out.points.reserve(reservable(path, e.count));
    for (std::size_t p = 0; p < e.count; ++p) {
      ++line_no;
      if (!std::getline(in, line))
        return fail("file ends after " + std::to_string(p) + " of " + std::to_string(e.count) +
                    " vertices");
      strip_cr(line);
      std::string err;
      if (!parse_doubles(line, row, err))
        return fail(err + " (expected " + std::to_string(row.size()) + " vertex values)");
      auto val = [&](int k) { return row[static_cast<std::size_t>(k)]; };
      out.points.emplace_back(val(ix), val(iy), val(iz));
      if (normals) out.normals.emplace_back(val(inx), val(iny), val(inz));
      if (ii >= 0) out.intensities.push_back(static_cast<float>(val(ii)));
    }
    return "";
  }
  return fail("no vertex element");
}

}  // namespace sextant::pointcloud_io
