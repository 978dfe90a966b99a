#include "sextant/io/ros_map.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "sextant/io/atomic_file.hpp"
#include "sextant/io/pgm.hpp"

namespace sextant::map_io {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Drops a trailing "# comment" that is outside quotes (YAML: '#' after whitespace).
std::string_view strip_comment(std::string_view s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) {
      return s.substr(0, i);
    }
  }
  return s;
}

std::string_view unquote(std::string_view s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front())
    return s.substr(1, s.size() - 2);
  return s;
}

std::optional<double> parse_double(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Entry {
  std::string_view value;
  int line = 0;
};

std::string fmt_double(double v) {
  std::array<char, 32> buf{};
  auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  (void)ec;  // 32 chars always suffice for the shortest round-trip form of a double
  return std::string(buf.data(), ptr);
}

const char* mode_name(PixelMode m) {
  switch (m) {
    case PixelMode::kScale:
      return "scale";
    case PixelMode::kRaw:
      return "raw";
    case PixelMode::kTrinary:
      break;
  }
  return "trinary";
}

// Reads the map image as one 8-bit value per pixel, row 0 = top. PGM by our parser (exact
// errors); anything else (PNG, ...) through OpenCV, averaging the colour channels like
// map_server (alpha is ignored).
std::string read_map_image(const std::filesystem::path& path, GrayImage& out) {
  std::string bytes;
  if (std::string err = read_whole_file(path, bytes); !err.empty()) return err;
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2'))
    return parse_pgm(bytes, path.string(), out);
  // Only the raster formats map images come in reach OpenCV: cv::imdecode otherwise tries every
  // codec it was built with, and Debian's OpenCV 4.6 hands unknown bytes to GDCM (DICOM), which
  // crashes on crafted input (tests/fuzz/crashes/ros_map/opencv_gdcm_crash), and to GDAL, which
  // writes temporary files.
  const auto starts_with = [&](std::string_view magic) {
    return bytes.size() >= magic.size() && std::string_view(bytes).substr(0, magic.size()) == magic;
  };
  if (!starts_with("\x89PNG\r\n\x1a\n") && !starts_with("\xff\xd8\xff") && !starts_with("BM") &&
      !starts_with(std::string_view("II*\0", 4)) && !starts_with(std::string_view("MM\0*", 4)))
    return path.string() + ": not a PGM, PNG, JPEG, BMP or TIFF image";
  std::vector<unsigned char> buf(bytes.begin(), bytes.end());
  cv::Mat img;
  try {
    img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    img = cv::Mat();
  }
  if (img.empty()) return path.string() + ": not a PGM and not an image OpenCV can decode";
  if (static_cast<std::int64_t>(img.cols) * img.rows > kMaxCells)
    return path.string() + ": image too large";
  if (img.depth() == CV_16U) {
    // 16-bit PNGs: scale to 8 bits, round(v * 255 / 65535), as the PGM reader does.
    cv::Mat eight;
    img.convertTo(eight, CV_8U, 255.0 / 65535.0);
    img = eight;
  }
  if (img.depth() != CV_8U) return path.string() + ": only 8- and 16-bit images are supported";
  const int ch = img.channels();
  const int colour = (ch == 2 || ch == 4) ? ch - 1 : ch;
  out.width = img.cols;
  out.height = img.rows;
  out.pixels.resize(static_cast<std::size_t>(img.cols) * static_cast<std::size_t>(img.rows));
  for (int r = 0; r < img.rows; ++r) {
    const unsigned char* row = img.ptr<unsigned char>(r);
    for (int c = 0; c < img.cols; ++c) {
      int sum = 0;
      for (int k = 0; k < colour; ++k) sum += row[c * ch + k];
      out.pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(img.cols) +
                 static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(sum / colour);
    }
  }
  return "";
}

}  // namespace

std::int8_t pixel_to_cell(std::uint8_t pixel, const RosMapMetadata& meta) noexcept {
  const int c = meta.negate ? 255 - pixel : pixel;
  if (meta.mode == PixelMode::kRaw) {
    // map_server copies the byte; values outside {-1} U [0,100] are not occupancies.
    const auto v = static_cast<std::int8_t>(static_cast<std::uint8_t>(c));
    return (v >= 0 && v <= 100) ? v : kUnknown;
  }
  const double occ = (255.0 - c) / 255.0;
  if (occ > meta.occupied_thresh) return kOccupied;
  if (occ < meta.free_thresh) return kFree;
  if (meta.mode == PixelMode::kTrinary) return kUnknown;
  // ROS 1 image_loader: value = 1 + 98 * ratio, truncated to int.
  const double ratio = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
  return static_cast<std::int8_t>(1 + static_cast<int>(98.0 * ratio));
}

std::string parse_ros_map_yaml(std::string_view text, std::string_view name, RosMapMetadata& out) {
  const std::string file(name);
  constexpr std::array<std::string_view, 7> kKeys = {
      "image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"};
  std::array<std::optional<Entry>, kKeys.size()> found;
  int line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    std::string_view body = trim(strip_comment(line));
    if (body.empty() || body == "---" || body == "...") continue;
    const bool indented = !line.empty() && (line.front() == ' ' || line.front() == '\t');
    const std::size_t colon = body.find(':');
    if (colon == std::string_view::npos) {
      if (indented) continue;  // continuation of an ignored nested value
      return file + ":" + std::to_string(line_no) + ": expected 'key: value', got '" +
             std::string(body) + "'";
    }
    if (indented) continue;  // nested keys belong to keys we ignore
    const std::string_view key = trim(body.substr(0, colon));
    const std::string_view value = trim(body.substr(colon + 1));
    for (std::size_t k = 0; k < kKeys.size(); ++k) {
      if (key != kKeys[k]) continue;
      if (found[k])
        return file + ":" + std::to_string(line_no) + ": field '" + std::string(key) +
               "' repeated (first on line " + std::to_string(found[k]->line) + ")";
      found[k] = Entry{value, line_no};
    }
    if (end == text.size()) break;
  }
  auto at = [&](std::size_t k) {
    return file + ":" + std::to_string(found[k]->line) + ": field '" + std::string(kKeys[k]) +
           "': ";
  };
  RosMapMetadata meta;
  for (std::size_t k : {0u, 1u, 2u}) {
    if (!found[k]) return file + ": field '" + std::string(kKeys[k]) + "' missing";
  }
  meta.image = std::string(unquote(found[0]->value));
  if (meta.image.empty()) return at(0) + "empty";
  {
    auto r = parse_double(found[1]->value);
    if (!r || *r <= 0.0)
      return at(1) + "expected a positive number, got '" + std::string(found[1]->value) + "'";
    if (*r < kMinResolution || *r > kMaxResolution)
      return at(1) + "'" + std::string(found[1]->value) + "' is outside [" +
             fmt_double(kMinResolution) + ", " + fmt_double(kMaxResolution) + "] m per cell";
    meta.resolution = *r;
  }
  {
    std::string_view v = found[2]->value;
    if (v.size() < 2 || v.front() != '[' || v.back() != ']')
      return at(2) + "expected [x, y, yaw], got '" + std::string(v) + "'";
    v = v.substr(1, v.size() - 2);
    int n = 0;
    while (true) {
      const std::size_t comma = v.find(',');
      const std::string_view item = comma == std::string_view::npos ? v : v.substr(0, comma);
      auto r = parse_double(item);
      if (!r)
        return at(2) + "element " + std::to_string(n) + " '" + std::string(trim(item)) +
               "' is not a number";
      if (n >= 3) return at(2) + "expected 3 elements [x, y, yaw], got more";
      const double bound = n < 2 ? kMaxOriginXY : kMaxOriginYaw;
      if (std::abs(*r) > bound)
        return at(2) + "element " + std::to_string(n) + " '" + std::string(trim(item)) +
               "' is outside [-" + fmt_double(bound) + ", " + fmt_double(bound) + "]" +
               (n < 2 ? " m" : " rad");
      meta.origin[n++] = *r;
      if (comma == std::string_view::npos) break;
      v = v.substr(comma + 1);
    }
    if (n != 3) return at(2) + "expected 3 elements [x, y, yaw], got " + std::to_string(n);
  }
  if (found[3]) {
    const std::string_view v = unquote(found[3]->value);
    if (v == "0" || v == "false" || v == "False")
      meta.negate = false;
    else if (v == "1" || v == "true" || v == "True")
      meta.negate = true;
    else
      return at(3) + "expected 0 or 1, got '" + std::string(v) + "'";
  }
  for (std::size_t k : {4u, 5u}) {
    if (!found[k]) continue;
    auto r = parse_double(found[k]->value);
    if (!r || *r < 0.0 || *r > 1.0)
      return at(k) + "expected a number in [0, 1], got '" + std::string(found[k]->value) + "'";
    (k == 4 ? meta.occupied_thresh : meta.free_thresh) = *r;
  }
  if (meta.free_thresh > meta.occupied_thresh)
    return file + ": field 'free_thresh' " + fmt_double(meta.free_thresh) +
           " exceeds 'occupied_thresh' " + fmt_double(meta.occupied_thresh);
  if (found[6]) {
    const std::string_view v = unquote(found[6]->value);
    if (v == "trinary")
      meta.mode = PixelMode::kTrinary;
    else if (v == "scale")
      meta.mode = PixelMode::kScale;
    else if (v == "raw")
      meta.mode = PixelMode::kRaw;
    else
      return at(6) + "expected trinary, scale or raw, got '" + std::string(v) + "'";
  }
  if (meta.mode == PixelMode::kScale && meta.free_thresh == meta.occupied_thresh)
    return file + ": field 'free_thresh' must be below 'occupied_thresh' in scale mode";
  out = std::move(meta);
  return "";
}

std::string read_ros_map(const std::filesystem::path& yaml_path, GridMap& map,
                         RosMapMetadata* meta_out) {
  std::string text;
  if (std::string err = read_whole_file(yaml_path, text, kMaxYamlFileBytes); !err.empty())
    return err;
  RosMapMetadata meta;
  if (std::string err = parse_ros_map_yaml(text, yaml_path.string(), meta); !err.empty())
    return err;
  std::filesystem::path image_path(meta.image);
  if (image_path.is_relative()) image_path = yaml_path.parent_path() / image_path;
  GrayImage img;
  if (std::string err = read_map_image(image_path, img); !err.empty())
    return yaml_path.string() + ": field 'image': " + err;
  map = ros_map_from_image(img, meta);
  if (meta_out) *meta_out = std::move(meta);
  return "";
}

GridMap ros_map_from_image(const GrayImage& img, const RosMapMetadata& meta) {
  GridMap m;
  m.resolution = meta.resolution;
  m.origin_x = meta.origin[0];
  m.origin_y = meta.origin[1];
  m.origin_yaw = meta.origin[2];
  m.resize(img.width, img.height);
  // Image row 0 is the top of the map; GridMap row 0 is the bottom.
  for (int r = 0; r < img.height; ++r) {
    const std::size_t src = static_cast<std::size_t>(r) * static_cast<std::size_t>(img.width);
    const int row = img.height - 1 - r;
    for (int c = 0; c < img.width; ++c)
      m.at(c, row) = pixel_to_cell(img.pixels[src + static_cast<std::size_t>(c)], meta);
  }
  return m;
}

std::string write_ros_map(const std::filesystem::path& yaml_path, const GridMap& map,
                          const RosMapWriteOptions& options) {
  if (std::string err = map.validate(); !err.empty()) return yaml_path.string() + ": map " + err;
  if (options.free_max < 0 || options.free_max > 100 || options.occupied_min < 0 ||
      options.occupied_min > 100 || options.free_max >= options.occupied_min)
    return yaml_path.string() +
           ": options 'free_max'/'occupied_min' must satisfy 0 <= free_max < occupied_min <= 100";
  const std::string image_name =
      options.image_name.empty() ? yaml_path.stem().string() + ".pgm" : options.image_name;
  GrayImage img;
  img.width = map.width;
  img.height = map.height;
  img.pixels.resize(map.cells.size());
  for (int r = 0; r < map.height; ++r) {
    const int row = map.height - 1 - r;
    for (int c = 0; c < map.width; ++c) {
      const int v = map.at(c, row);
      std::uint8_t px = 205;
      switch (options.mode) {
        case PixelMode::kTrinary:
          if (v >= 0 && v <= options.free_max)
            px = 254;
          else if (v >= options.occupied_min)
            px = 0;
          break;
        case PixelMode::kScale:
          if (v >= 0) px = static_cast<std::uint8_t>(255 - std::lround(2.55 * v));
          break;
        case PixelMode::kRaw:
          px = static_cast<std::uint8_t>(static_cast<std::int8_t>(v));
          break;
      }
      img.pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(map.width) +
                 static_cast<std::size_t>(c)] = px;
    }
  }
  if (std::string err = write_pgm(yaml_path.parent_path() / image_name, img); !err.empty())
    return err;
  std::string yaml;
  // Plain names stay plain (as map_saver writes them); anything YAML could misread is quoted.
  const bool plain = !image_name.empty() &&
                     image_name.find_first_not_of(
                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-/") ==
                         std::string::npos;
  if (!plain && image_name.find('"') != std::string::npos)
    return yaml_path.string() + ": option 'image_name' must not contain '\"'";
  yaml += "image: " + (plain ? image_name : "\"" + image_name + "\"") + "\n";
  yaml += std::string("mode: ") + mode_name(options.mode) + "\n";
  yaml += "resolution: " + fmt_double(map.resolution) + "\n";
  yaml += "origin: [" + fmt_double(map.origin_x) + ", " + fmt_double(map.origin_y) + ", " +
          fmt_double(map.origin_yaw) + "]\n";
  yaml += "negate: 0\n";
  // map_saver's thresholds: 205 grey gives p = 50/255 = 0.19608 > 0.196, i.e. unknown.
  yaml += "occupied_thresh: 0.65\n";
  yaml += "free_thresh: 0.196\n";
  return write_file_atomically(yaml_path, yaml);
}

}  // namespace sextant::map_io
