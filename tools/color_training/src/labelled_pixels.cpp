#include "sextant/color_training/labelled_pixels.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace sextant::color_training {
namespace {

bool inside(const RegionLabel& l, double x, double y, double grow) {
  if (l.circle) return std::hypot(x - l.a, y - l.b) <= l.c + grow;
  return x >= l.a - grow && x <= l.a + l.c + grow && y >= l.b - grow && y <= l.b + l.d + grow;
}

std::string load(const std::string& path, cv::Mat& bgr) {
  bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) return path + ": cannot read image";
  return "";
}

void push(std::vector<double>& v, const cv::Vec3b& p) {
  v.insert(v.end(), {double(p[2]), double(p[1]), double(p[0])});
}

}  // namespace

std::string read_regions(const std::string& path, std::vector<RegionLabel>& out,
                         const std::string& image_root) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  const std::filesystem::path base = image_root.empty() ? std::filesystem::path(path).parent_path()
                                                        : std::filesystem::path(image_root);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> f;
    std::istringstream ss(line);
    for (std::string s; std::getline(ss, s, ',');)
      f.push_back(s.substr(0, s.find_last_not_of(" \r") + 1));
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (f.size() < 2) return where + "expected image,circle|rect,...";
    RegionLabel l;
    l.image = std::filesystem::path(f[0]).is_absolute() ? f[0] : (base / f[0]).string();
    if (f[1] == "circle") {
      if (f.size() != 5) return where + "circle needs cx,cy,r";
    } else if (f[1] == "rect") {
      if (f.size() != 6) return where + "rect needs x0,y0,width,height";
      l.circle = false;
    } else {
      return where + "shape must be circle or rect, got '" + f[1] + "'";
    }
    double* dst[4] = {&l.a, &l.b, &l.c, &l.d};
    for (std::size_t i = 2; i < f.size(); ++i) {
      char* end = nullptr;
      *dst[i - 2] = std::strtod(f[i].c_str(), &end);
      if (end == f[i].c_str() || *end != '\0' || !std::isfinite(*dst[i - 2]))
        return where + "field " + std::to_string(i + 1) + " is not a number";
    }
    if (l.c <= 0 || (!l.circle && l.d <= 0)) return where + "size must be > 0";
    out.push_back(l);
  }
  if (out.empty()) return path + ": no regions";
  return "";
}

std::string collect_region_pixels(const std::vector<RegionLabel>& labels, double margin, int stride,
                                  std::vector<double>& pos, std::vector<double>& neg) {
  std::map<std::string, std::vector<const RegionLabel*>> by_image;
  for (const auto& l : labels) by_image[l.image].push_back(&l);
  for (const auto& [image, shapes] : by_image) {
    cv::Mat bgr;
    if (auto e = load(image, bgr); !e.empty()) return e;
    long count = 0;
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const double cx = x + 0.5, cy = y + 0.5;
        bool in = false, near = false;
        for (const auto* s : shapes) {
          in = in || inside(*s, cx, cy, 0.0);
          near = near || inside(*s, cx, cy, margin);
        }
        if (in) {
          push(pos, bgr.at<cv::Vec3b>(y, x));
        } else if (!near && (++count % stride) == 0) {
          push(neg, bgr.at<cv::Vec3b>(y, x));
        }
      }
  }
  return "";
}

std::string collect_mask_pixels(const std::string& image, const std::string& mask, int stride,
                                std::vector<double>& pos, std::vector<double>& neg) {
  cv::Mat bgr;
  if (auto e = load(image, bgr); !e.empty()) return e;
  const cv::Mat m = cv::imread(mask, cv::IMREAD_GRAYSCALE);
  if (m.empty()) return mask + ": cannot read mask image";
  if (m.size() != bgr.size()) return mask + ": mask size differs from " + image;
  long count = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      if (m.at<std::uint8_t>(y, x)) {
        push(pos, bgr.at<cv::Vec3b>(y, x));
      } else if ((++count % stride) == 0) {
        push(neg, bgr.at<cv::Vec3b>(y, x));
      }
    }
  return "";
}

std::string collect_frame_pixels(const std::vector<std::string>& images, int stride,
                                 std::vector<double>& out) {
  for (const auto& image : images) {
    cv::Mat bgr;
    if (auto e = load(image, bgr); !e.empty()) return e;
    for (int y = 0; y < bgr.rows; y += stride)
      for (int x = 0; x < bgr.cols; x += stride) push(out, bgr.at<cv::Vec3b>(y, x));
  }
  return "";
}

Pixels to_matrix(const std::vector<double>& v) {
  Pixels m(3, static_cast<Eigen::Index>(v.size() / 3));
  for (Eigen::Index i = 0; i < m.cols(); ++i)
    m.col(i) = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return m;
}

}  // namespace sextant::color_training
