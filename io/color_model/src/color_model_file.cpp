#include "sextant/io/color_model_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace sextant::io {
namespace {

// A model file is a few kB; anything over this is not one.
constexpr std::size_t kMaxModelBytes = std::size_t{1} << 20;

// Reads a regular file of at most kMaxModelBytes. A FIFO, /dev/zero or a socket is refused
// without reading (O_NONBLOCK: opening a FIFO nobody writes does not block).
std::string read_model_text(const std::string& path, std::string& out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return path + ": cannot open: " + std::strerror(errno);
  struct stat st {};
  std::string err;
  if (::fstat(fd, &st) != 0)
    err = path + ": cannot stat: " + std::strerror(errno);
  else if (!S_ISREG(st.st_mode))
    err = path + ": not a regular file";
  else if (static_cast<std::uint64_t>(st.st_size) > kMaxModelBytes)
    err = path + ": size " + std::to_string(st.st_size) + " bytes exceeds the limit of " +
          std::to_string(kMaxModelBytes) + " bytes for a colour model";
  std::string text;
  char buf[4096];
  while (err.empty()) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) err = path + ": read failed: " + std::strerror(errno);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxModelBytes)
      err = path + ": grew past " + std::to_string(kMaxModelBytes) + " bytes while read";
  }
  ::close(fd);
  if (err.empty()) out = std::move(text);
  return err;
}

struct LineReader {
  std::istringstream in;
  std::string path;
  int line_no = 0;
  // Next non-empty, non-comment line split into words; false at end of file.
  bool next(std::vector<std::string>& words) {
    std::string line;
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ss(line);
      words.clear();
      for (std::string w; ss >> w;) words.push_back(w);
      if (!words.empty()) return true;
    }
    return false;
  }
  [[nodiscard]] std::string err(const std::string& what) const {
    return path + ":" + std::to_string(line_no) + ": " + what;
  }
};

bool parse_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

std::string read_mixture(LineReader& r, const std::string& key, bool allow_zero, int& k,
                         gmm::GaussianMixture<3>& mix) {
  std::vector<std::string> w;
  if (!r.next(w)) return r.err("unexpected end of file, expected '" + key + " K'");
  if (w.size() != 2 || w[0] != key) return r.err("expected '" + key + " K'");
  double kd = 0;
  if (!parse_double(w[1], kd) || kd != std::floor(kd) || kd < (allow_zero ? 0 : 1) ||
      kd > gmm::kMaxComponents)
    return r.err(key + ": K must be an integer in [" + (allow_zero ? "0" : "1") + ", " +
                 std::to_string(gmm::kMaxComponents) + "]");
  k = static_cast<int>(kd);
  if (k == 0) return "";
  std::array<double, gmm::kMaxComponents> wt{};
  std::array<Eigen::Vector3d, gmm::kMaxComponents> mu;
  std::array<Eigen::Matrix3d, gmm::kMaxComponents> cov;
  for (int i = 0; i < k; ++i) {
    if (!r.next(w))
      return r.err("unexpected end of file in " + key + ", expected component " +
                   std::to_string(i));
    if (w[0] != "component")
      return r.err("expected 'component' line " + std::to_string(i) + " of " + key);
    if (w.size() != 11)
      return r.err("component: expected 10 numbers (w, 3 mean, 6 covariance), got " +
                   std::to_string(w.size() - 1));
    std::array<double, 10> v{};
    static const char* names[10] = {"weight", "mean[0]", "mean[1]", "mean[2]", "cov00",
                                    "cov01",  "cov02",   "cov11",   "cov12",   "cov22"};
    for (int j = 0; j < 10; ++j) {
      if (!parse_double(w[j + 1], v[j]))
        return r.err(std::string("component: ") + names[j] + " is not a number");
      if (!std::isfinite(v[j]))
        return r.err(std::string("component: ") + names[j] + " is not finite (" + w[j + 1] + ")");
    }
    if (!(v[0] > 0.0)) return r.err("component: weight must be > 0");
    wt[i] = v[0];
    mu[i] = Eigen::Vector3d(v[1], v[2], v[3]);
    cov[i] << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
    if (Eigen::LLT<Eigen::Matrix3d>(cov[i]).info() != Eigen::Success)
      return r.err("component: covariance is not positive definite");
  }
  double sum = 0;
  for (int i = 0; i < k; ++i) sum += wt[i];
  if (std::abs(sum - 1.0) > 1e-6)
    return r.err(key + ": weights sum to " + std::to_string(sum) + ", must be 1");
  if (!mix.set(k, wt, mu, cov)) return r.err(key + ": invalid mixture");
  return "";
}

void write_mixture(std::ostream& o, const gmm::GaussianMixture<3>& m) {
  for (int i = 0; i < m.components(); ++i) {
    const auto& c = m.component(i);
    const auto& s = c.covariance();
    o << "component " << m.weight(i) << ' ' << c.mean()(0) << ' ' << c.mean()(1) << ' '
      << c.mean()(2) << ' ' << s(0, 0) << ' ' << s(0, 1) << ' ' << s(0, 2) << ' ' << s(1, 1) << ' '
      << s(1, 2) << ' ' << s(2, 2) << '\n';
  }
}

}  // namespace

std::string read_color_model(const std::string& path, ball_detector::ColorModel& model) {
  LineReader r;
  r.path = path;
  std::string text;
  if (std::string e = read_model_text(path, text); !e.empty()) return e;
  r.in.str(std::move(text));
  std::vector<std::string> w;
  if (!r.next(w)) return r.err("empty file");
  if (w.size() != 2 || w[0] != "sextant_color_model")
    return r.err("not a colour model (expected 'sextant_color_model 1')");
  if (w[1] != "1") return r.err("unsupported version " + w[1]);
  ball_detector::ColorModel m;
  if (!r.next(w) || w.size() != 2 || w[0] != "color_space")
    return r.err("expected 'color_space rgb|ycrcb|hsv'");
  const auto space = ball_detector::parse_color_space(w[1]);
  if (!space) return r.err("color_space: unknown '" + w[1] + "' (rgb, ycrcb or hsv)");
  m.space = *space;
  if (!r.next(w) || w.size() != 2 || w[0] != "threshold")
    return r.err("expected 'threshold <number>'");
  if (!parse_double(w[1], m.threshold) || !std::isfinite(m.threshold))
    return r.err("threshold: not a finite number");
  int k = 0;
  if (auto e = read_mixture(r, "ball_components", false, k, m.mixture); !e.empty()) return e;
  if (auto e = read_mixture(r, "background_components", true, k, m.background); !e.empty())
    return e;
  m.has_background = k > 0;
  if (r.next(w)) return r.err("unexpected content after the model");
  model = m;
  return "";
}

std::string write_color_model(const std::string& path, const ball_detector::ColorModel& m) {
  std::ofstream o(path);
  if (!o) return path + ": cannot write";
  o << std::setprecision(17);
  o << "# Sextant colour model (format: "
       "tools/color_training/include/sextant/io/color_model_file.hpp)\n";
  o << "sextant_color_model 1\ncolor_space " << ball_detector::color_space_name(m.space)
    << "\nthreshold " << m.threshold << "\nball_components " << m.mixture.components() << '\n';
  write_mixture(o, m.mixture);
  o << "background_components " << (m.has_background ? m.background.components() : 0) << '\n';
  if (m.has_background) write_mixture(o, m.background);
  o.flush();
  if (!o) return path + ": write failed";
  return "";
}

std::string read_pixel_csv(const std::string& path, Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  std::string line;
  int line_no = 0;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (line_no == 1 && line.find_first_not_of("rgbRGB, \r") == std::string::npos)
      continue;  // header
    std::array<double, 3> c{};
    std::istringstream ss(line);
    std::string field;
    int n = 0;
    while (std::getline(ss, field, ',')) {
      if (n >= 3) return path + ":" + std::to_string(line_no) + ": more than 3 fields";
      if (!parse_double(field.substr(0, field.find_last_not_of(" \r") + 1), c[n]) ||
          !(c[n] >= 0 && c[n] <= 255))
        return path + ":" + std::to_string(line_no) + ": field " + std::to_string(n + 1) +
               " is not a value in [0, 255]";
      ++n;
    }
    if (n != 3) return path + ":" + std::to_string(line_no) + ": expected r,g,b";
    v.insert(v.end(), c.begin(), c.end());
  }
  if (v.empty()) return path + ": no pixels";
  rgb = Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>(
      v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
  return "";
}

}  // namespace sextant::io
