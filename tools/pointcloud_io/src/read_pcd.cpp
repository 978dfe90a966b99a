// PCD v0.5/v0.7 (PCL's format): a text header, then DATA ascii or binary (row-major records).
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "text_reading.hpp"

namespace sextant::pointcloud_io {

namespace {

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  // byte offset in a binary record
  std::size_t column = 0;  // first column in an ascii record
};

double decode(const unsigned char* p, const Field& f) {
  auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  if (f.type == 'F') return f.size == 8 ? get(double{}) : get(float{});
  if (f.type == 'I') {
    switch (f.size) {
      case 1:
        return get(std::int8_t{});
      case 2:
        return get(std::int16_t{});
      case 4:
        return get(std::int32_t{});
      default:
        return get(std::int64_t{});
    }
  }
  switch (f.size) {
    case 1:
      return get(std::uint8_t{});
    case 2:
      return get(std::uint16_t{});
    case 4:
      return get(std::uint32_t{});
    default:
      return get(std::uint64_t{});
  }
}

}  // namespace

std::string read_pcd(const std::string& path, PointCloud& out) {
  out = PointCloud{};
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ":0: cannot open";
  std::vector<Field> fields;
  std::size_t points = 0;
  bool have_points = false;
  std::string data;
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& what) {
    out = PointCloud{};
    return path + ":" + std::to_string(line_no) + ": " + what;
  };
  while (data.empty() && std::getline(in, line)) {
    ++line_no;
    strip_cr(line);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    std::vector<std::string> v;
    for (std::string t; ls >> t;) v.push_back(t);
    if (key == "VERSION" || key == "VIEWPOINT" || key == "WIDTH" || key == "HEIGHT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      fields.assign(v.size(), Field{});
      for (std::size_t i = 0; i < v.size(); ++i) fields[i].name = v[i];
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (v.size() != fields.size())
        return fail(key + " has " + std::to_string(v.size()) + " entries for " +
                    std::to_string(fields.size()) + " FIELDS");
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (key == "TYPE") {
          if (v[i].size() != 1 || std::string("FIU").find(v[i][0]) == std::string::npos)
            return fail("TYPE '" + v[i] + "' is not F, I or U");
          fields[i].type = v[i][0];
        } else {
          std::size_t n = 0;
          if (!parse_size(v[i], n) || n == 0)
            return fail(key + " entry '" + v[i] + "' is not a positive integer");
          if (key == "SIZE") {
            if (n != 1 && n != 2 && n != 4 && n != 8)
              return fail("SIZE " + v[i] + " is not 1, 2, 4 or 8");
            fields[i].size = n;
          } else {
            fields[i].count = n;
          }
        }
      }
    } else if (key == "POINTS") {
      if (v.size() != 1 || !parse_size(v[0], points))
        return fail("POINTS needs one non-negative integer");
      have_points = true;
    } else if (key == "DATA") {
      if (v.size() != 1) return fail("DATA needs one of ascii, binary");
      data = v[0];
    } else {
      return fail("unknown header keyword '" + key + "'");
    }
  }
  if (data.empty()) return fail("no DATA line");
  if (!have_points) return fail("no POINTS line before DATA");
  if (data != "ascii" && data != "binary")
    return fail("DATA " + data + " is not supported (ascii, binary)");
  std::size_t record = 0, columns = 0;
  int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ii = -1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    // decode() reads a float or a double for TYPE F: a 1- or 2-byte F field would read past it.
    if (fields[i].type == 'F' && fields[i].size != 4 && fields[i].size != 8)
      return fail("field '" + fields[i].name + "': TYPE F needs SIZE 4 or 8, not " +
                  std::to_string(fields[i].size));
    // Every element takes at least a byte of the file: a larger COUNT is corrupt (and would ask
    // for a record buffer of that size).
    if (fields[i].count > reservable(path, fields[i].count))
      return fail("field '" + fields[i].name + "': COUNT " + std::to_string(fields[i].count) +
                  " is larger than the file");
    fields[i].offset = record;
    fields[i].column = columns;
    record += fields[i].size * fields[i].count;
    columns += fields[i].count;
    const auto& n = fields[i].name;
    const int k = static_cast<int>(i);
    if (n == "x") ix = k;
    if (n == "y") iy = k;
    if (n == "z") iz = k;
    if (n == "normal_x") inx = k;
    if (n == "normal_y") iny = k;
    if (n == "normal_z") inz = k;
    if (n == "intensity") ii = k;
  }
  if (ix < 0 || iy < 0 || iz < 0) return fail("FIELDS lack x, y or z");
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  out.points.reserve(reservable(path, points));
  if (normals) out.normals.reserve(reservable(path, points));
  if (ii >= 0) out.intensities.reserve(reservable(path, points));
  if (data == "binary") {
    std::vector<unsigned char> buf(record);
    for (std::size_t p = 0; p < points; ++p) {
      if (!in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(record)))
        return fail("binary data ends after " + std::to_string(p) + " of " +
                    std::to_string(points) + " points");
      auto val = [&](int f) {
        return decode(buf.data() + fields[static_cast<std::size_t>(f)].offset,
                      fields[static_cast<std::size_t>(f)]);
      };
      out.points.emplace_back(val(ix), val(iy), val(iz));
      if (normals) out.normals.emplace_back(val(inx), val(iny), val(inz));
      if (ii >= 0) out.intensities.push_back(static_cast<float>(val(ii)));
    }
    return "";
  }
  std::vector<double> row(columns);
  for (std::size_t p = 0; p < points; ++p) {
    if (!std::getline(in, line)) {
      ++line_no;
      return fail("data ends after " + std::to_string(p) + " of " + std::to_string(points) +
                  " points");
    }
    ++line_no;
    strip_cr(line);
    std::string err;
    if (!parse_doubles(line, row, err))
      return fail(err + " (expected " + std::to_string(columns) + " values)");
    auto val = [&](int f) { return row[fields[static_cast<std::size_t>(f)].column]; };
    out.points.emplace_back(val(ix), val(iy), val(iz));
    if (normals) out.normals.emplace_back(val(inx), val(iny), val(inz));
    if (ii >= 0) out.intensities.push_back(static_cast<float>(val(ii)));
  }
  return "";
}

}  // namespace sextant::pointcloud_io
