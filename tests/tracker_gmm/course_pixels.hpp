#pragma once
// Loads ../shared/data/course/w1/ball_pixels_rgb.csv ("r,g,b" header, one pixel per line).
#include <Eigen/Core>
#include <fstream>
#include <string>
#include <vector>

namespace tracker_test {

inline std::string course_pixels_path() {
  return std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w1/ball_pixels_rgb.csv";
}

// Empty when the file is missing.
inline Eigen::Matrix<double, 3, Eigen::Dynamic> load_course_pixels() {
  std::ifstream f(course_pixels_path());
  std::vector<double> v;
  std::string line;
  std::getline(f, line);
  int r, g, b;
  char c1, c2;
  while (f >> r >> c1 >> g >> c2 >> b) {
    v.push_back(r);
    v.push_back(g);
    v.push_back(b);
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> x(3, static_cast<Eigen::Index>(v.size() / 3));
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    x.col(i) = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return x;
}

}  // namespace tracker_test
