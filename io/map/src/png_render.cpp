#include "sextant/io/png_render.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <vector>

#include "sextant/io/atomic_file.hpp"

namespace sextant::map_io {

GrayImage render_map(const GridMap& map) {
  GrayImage img;
  img.width = map.width;
  img.height = map.height;
  img.pixels.resize(static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height));
  for (int r = 0; r < map.height; ++r) {
    const int row = map.height - 1 - r;
    for (int c = 0; c < map.width; ++c) {
      const int v = map.at(c, row);
      const int px = v < 0 ? 205 : 255 - (v * 255 + 50) / 100;
      img.pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(map.width) +
                 static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(px);
    }
  }
  return img;
}

std::string write_map_png(const std::filesystem::path& path, const GridMap& map) {
  if (std::string err = map.validate(); !err.empty()) return path.string() + ": map " + err;
  GrayImage img = render_map(map);
  cv::Mat mat(img.height, img.width, CV_8UC1, img.pixels.data());
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", mat, png)) return path.string() + ": PNG encoding failed";
  } catch (const cv::Exception& e) {
    return path.string() + ": PNG encoding failed: " + e.what();
  }
  return write_file_atomically(
      path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace sextant::map_io
