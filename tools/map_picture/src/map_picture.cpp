#include "sextant/map_picture/map_picture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <vector>

#include "sextant/io/atomic_file.hpp"
#include "sextant/io/map_crop.hpp"
#include "sextant/io/png_render.hpp"

namespace sextant::map_picture {

std::span<const LegendEntry> map_cell_legend() {
  // The grey values of map_io::render_map (unknown 205, as map_saver).
  static const std::array<LegendEntry, 3> k = {LegendEntry{"occupied", cv::Scalar(0, 0, 0)},
                                               LegendEntry{"free", cv::Scalar(255, 255, 255)},
                                               LegendEntry{"unknown", cv::Scalar(205, 205, 205)}};
  return k;
}

double scale_bar_metres(double max_metres) {
  if (!(max_metres > 0.0) || !std::isfinite(max_metres)) return 0.0;
  const double p = std::pow(10.0, std::floor(std::log10(max_metres)));
  for (const double m : {5.0, 2.0, 1.0}) {
    if (m * p <= max_metres * (1.0 + 1e-12)) return m * p;
  }
  return p;
}

namespace {

std::string metres_label(double m) {
  char buf[32];
  if (m >= 1.0)
    std::snprintf(buf, sizeof buf, "%g m", m);
  else
    std::snprintf(buf, sizeof buf, "%g cm", m * 100.0);
  return buf;
}

// A white box with a thin dark border behind text and samples.
void panel(cv::Mat& img, const cv::Rect& r) {
  const cv::Rect clipped = r & cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat roi = img(clipped);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.15, white, 0.85, 0.0, roi);
  cv::rectangle(img, clipped, cv::Scalar(60, 60, 60), 1);
}

// Text height follows the picture: 0.4 (about 9 px) for small pictures up to 0.8 for large ones.
double font_scale(const cv::Mat& img) {
  return std::clamp(std::min(img.cols, img.rows) / 900.0, 0.4, 0.8);
}

}  // namespace

void annotate(cv::Mat& bgr, double metres_per_pixel, std::span<const LegendEntry> entries) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || !(metres_per_pixel > 0.0)) return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double fs = font_scale(bgr);
  const int th = fs >= 0.6 ? 2 : 1;
  int base = 0;
  const int text_h = cv::getTextSize("Ag", font, fs, th, &base).height;
  const int pad = std::max(4, text_h / 2);

  // Scale bar: bottom left, at most a fifth of the width.
  const double bar_m = scale_bar_metres(0.2 * bgr.cols * metres_per_pixel);
  if (bar_m > 0.0) {
    const int bar_px = std::max(1, static_cast<int>(std::lround(bar_m / metres_per_pixel)));
    const std::string label = metres_label(bar_m);
    const int label_w = cv::getTextSize(label, font, fs, th, &base).width;
    const int w = std::max(bar_px, label_w) + 2 * pad, h = text_h + 3 * pad + 6;
    const cv::Rect box(pad, bgr.rows - h - pad, w, h);
    panel(bgr, box);
    const int y = box.y + box.height - pad - 3, x0 = box.x + pad;
    cv::rectangle(bgr, cv::Rect(x0, y - 3, bar_px, 6), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::rectangle(bgr, cv::Rect(x0, y - 3, bar_px / 2, 6), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(bgr, cv::Rect(x0, y - 3, bar_px, 6), cv::Scalar(0, 0, 0), 1);
    cv::putText(bgr, label, cv::Point(x0, box.y + pad + text_h), font, fs, cv::Scalar(0, 0, 0), th,
                cv::LINE_AA);
  }

  draw_legend(bgr, entries);
}

void draw_legend(cv::Mat& bgr, std::span<const LegendEntry> entries) {
  // Legend: top right, one row per entry.
  if (entries.empty() || bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols < 120) return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double fs = font_scale(bgr);
  const int th = fs >= 0.6 ? 2 : 1;
  int base = 0;
  const int text_h = cv::getTextSize("Ag", font, fs, th, &base).height;
  const int pad = std::max(4, text_h / 2);
  const int sample = 2 * text_h;
  int label_w = 0;
  for (const LegendEntry& e : entries)
    label_w = std::max(label_w, cv::getTextSize(e.label, font, fs, th, &base).width);
  const int row_h = text_h + 2 * pad;
  const int w = sample + label_w + 4 * pad, h = static_cast<int>(entries.size()) * row_h + pad;
  const cv::Rect box(bgr.cols - w - pad, pad, w, h);
  panel(bgr, box);
  int y = box.y + pad;
  for (const LegendEntry& e : entries) {
    const cv::Rect s(box.x + pad, y, sample, text_h);
    if (e.line) {
      cv::line(bgr, {s.x, s.y + s.height / 2}, {s.x + s.width, s.y + s.height / 2}, e.colour, 2,
               cv::LINE_AA);
    } else {
      cv::rectangle(bgr, s, e.colour, cv::FILLED);
      cv::rectangle(bgr, s, cv::Scalar(60, 60, 60), 1);
    }
    cv::putText(bgr, e.label, cv::Point(s.x + sample + pad, y + text_h), font, fs,
                cv::Scalar(0, 0, 0), th, cv::LINE_AA);
    y += row_h;
  }
}

cv::Mat map_bgr(const map_io::GridMap& map, int scale) {
  const map_io::GrayImage g = map_io::render_map(map);
  const cv::Mat gray(g.height, g.width, CV_8UC1, const_cast<std::uint8_t*>(g.pixels.data()));
  cv::Mat img;
  cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  if (scale > 1) cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return img;
}

std::string write_png(const std::filesystem::path& path, const cv::Mat& bgr) {
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", bgr, png)) return path.string() + ": PNG encoding failed";
  } catch (const cv::Exception& e) {
    return path.string() + ": " + e.what();
  }
  return map_io::write_file_atomically(
      path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

std::string write_map_picture(const std::filesystem::path& path, const map_io::GridMap& map,
                              double margin) {
  if (const std::string e = map.validate(); !e.empty())
    return path.string() + ": map invalid: " + e;
  const map_io::GridMap shown =
      margin >= 0.0 ? map_io::crop_map(map, map_io::known_cells_box(map, {}, margin)) : map;
  cv::Mat img = map_bgr(shown);
  annotate(img, shown.resolution, map_cell_legend());
  return write_png(path, img);
}

}  // namespace sextant::map_picture
