// sextant-register: registers a source cloud onto a target cloud (PCD, PLY, VTK) and prints
// target_T_source, the fit, and optionally the error against a reference transform.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sextant/icp/registration.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "transform_file.hpp"

namespace {

constexpr const char* kHelp = R"(usage: sextant-register [options] <target> <source>

Registers <source> onto <target> by ICP and prints target_T_source (4x4, row-major) and the
fit. Clouds: .pcd (ascii/binary), .ply (ascii), .vtk (legacy ascii).

options (defaults in brackets):
  --method point|plane    point-to-point (SVD) or point-to-plane (Gauss-Newton) [point]
  --max-corr D            correspondence gate [m] [1.0]
  --iterations N          iteration cap [50]
  --epsilon E             stop when an increment moves < E m and < E rad [1e-6]
  --voxel V               voxel-grid edge for both clouds [m], 0 = off [0]
  --min-range R           crop points nearer than R to the cloud origin [m] [0]
  --max-range R           crop points farther than R, 0 = off [m] [0]
  --kernel none|huber|cauchy|gm   robust kernel [none]
  --kernel-scale K        kernel scale [m] [0.1]
  --normals K             neighbours per target normal [10]
  --coarse S              coarse-to-fine: every S-th source point until a step is < 5 cm and
                          < 0.01 rad, then all points; 1 = off [1]
  --init FILE             initial guess, 4x4 row-major text [identity]
  --reference FILE        print the error of the result against this 4x4 transform
  --repeat N              run N times and report the mean time [1]
  --help                  this text
Exit status: 0 registered, 1 bad input, 2 registration failed (status printed).
)";

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

int bad(const std::string& what) {
  std::fprintf(stderr, "sextant-register: %s (see --help)\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using sextant::icp::IcpConfig;
  IcpConfig cfg;
  std::string init_file, ref_file;
  std::vector<std::string> files;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](double& out) {
      if (i + 1 >= argc || !parse_double(argv[i + 1], out)) return false;
      ++i;
      return true;
    };
    double v = 0.0;
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "--method" && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m == "point")
        cfg.method = sextant::icp::IcpMethod::kPointToPoint;
      else if (m == "plane")
        cfg.method = sextant::icp::IcpMethod::kPointToPlane;
      else
        return bad("--method must be point or plane, got '" + m + "'");
    } else if (a == "--kernel" && i + 1 < argc) {
      const std::string k = argv[++i];
      using sextant::icp::RobustKernel;
      if (k == "none")
        cfg.kernel = RobustKernel::kNone;
      else if (k == "huber")
        cfg.kernel = RobustKernel::kHuber;
      else if (k == "cauchy")
        cfg.kernel = RobustKernel::kCauchy;
      else if (k == "gm")
        cfg.kernel = RobustKernel::kGemanMcClure;
      else
        return bad("--kernel must be none, huber, cauchy or gm, got '" + k + "'");
    } else if (a == "--max-corr") {
      if (!value(cfg.max_correspondence_distance)) return bad("--max-corr needs a number");
    } else if (a == "--iterations") {
      if (!value(v)) return bad("--iterations needs a number");
      cfg.max_iterations = static_cast<int>(v);
    } else if (a == "--epsilon") {
      if (!value(v)) return bad("--epsilon needs a number");
      cfg.translation_epsilon = cfg.rotation_epsilon = v;
    } else if (a == "--voxel") {
      if (!value(cfg.voxel_size)) return bad("--voxel needs a number");
    } else if (a == "--min-range") {
      if (!value(cfg.min_range)) return bad("--min-range needs a number");
    } else if (a == "--max-range") {
      if (!value(cfg.max_range)) return bad("--max-range needs a number");
    } else if (a == "--kernel-scale") {
      if (!value(cfg.kernel_scale)) return bad("--kernel-scale needs a number");
    } else if (a == "--normals") {
      if (!value(v)) return bad("--normals needs a number");
      cfg.normal_neighbors = static_cast<int>(v);
    } else if (a == "--coarse") {
      if (!value(v) || v < 1 || v > 1024) return bad("--coarse needs a number in [1, 1024]");
      cfg.coarse_stride = static_cast<std::size_t>(v);
    } else if (a == "--repeat") {
      if (!value(v) || v < 1) return bad("--repeat needs a number >= 1");
      repeat = static_cast<int>(v);
    } else if (a == "--init" && i + 1 < argc) {
      init_file = argv[++i];
    } else if (a == "--reference" && i + 1 < argc) {
      ref_file = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      return bad("unknown option or missing value: " + a);
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 2) return bad("need exactly two clouds: <target> <source>");
  sextant::pointcloud_io::PointCloud target, source;
  if (auto e = sextant::pointcloud_io::read_point_cloud(files[0], target); !e.empty())
    return bad(e);
  if (auto e = sextant::pointcloud_io::read_point_cloud(files[1], source); !e.empty())
    return bad(e);
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity(), ref = Eigen::Isometry3d::Identity();
  if (!init_file.empty()) {
    if (auto e = sextant::icp_tools::read_transform(init_file, init); !e.empty()) return bad(e);
  }
  if (!ref_file.empty()) {
    if (auto e = sextant::icp_tools::read_transform(ref_file, ref); !e.empty()) return bad(e);
  }
  cfg.max_points = std::max<std::size_t>({target.points.size(), source.points.size(), 1});
  if (auto e = cfg.validate(); !e.empty()) return bad("config: " + e);
  sextant::icp::Registration<3> reg(cfg);
  using Clock = std::chrono::steady_clock;
  double total_ms = 0.0;
  sextant::icp::RegistrationResult<3> r;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = Clock::now();
    const auto st = reg.set_target(target.points);
    r = reg.align(source.points, init);
    total_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (st != sextant::icp::RegistrationStatus::kOk) r.status = st;
  }
  std::printf("status %s\n", std::string(sextant::icp::to_string(r.status)).c_str());
  std::printf("target_T_source\n");
  const Eigen::Matrix4d m = r.transform.matrix();
  for (int i = 0; i < 4; ++i)
    std::printf("  % .7f % .7f % .7f % .7f\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
  std::printf("points target %zu -> %zu, source %zu -> %zu (invalid %zu, cropped %zu)\n",
              r.target.input, r.target.used, r.source.input, r.source.used,
              r.source.invalid + r.target.invalid, r.source.cropped + r.target.cropped);
  std::printf(
      "fit iterations %d converged %d inlier_ratio %.4f rmse %.6f m correspondences %zu degenerate "
      "%d (constraint %.3f)\n",
      r.iterations, r.converged ? 1 : 0, r.inlier_ratio, r.rmse, r.correspondences,
      r.degenerate ? 1 : 0, r.translation_constraint);
  std::printf("sigma translation [m] %.2e %.2e %.2e rotation [rad] %.2e %.2e %.2e\n",
              std::sqrt(r.covariance(0, 0)), std::sqrt(r.covariance(1, 1)),
              std::sqrt(r.covariance(2, 2)), std::sqrt(r.covariance(3, 3)),
              std::sqrt(r.covariance(4, 4)), std::sqrt(r.covariance(5, 5)));
  std::printf("time %.3f ms per registration (target preprocessing + align, mean of %d)\n",
              total_ms / repeat, repeat);
  if (!ref_file.empty()) {
    const auto e = sextant::icp_tools::pose_error(ref, r.transform);
    std::printf("error vs %s: translation %.4f m rotation %.4f deg max|entry diff| %.2e\n",
                ref_file.c_str(), e.translation, e.rotation * 180.0 / M_PI,
                (ref.matrix() - r.transform.matrix()).cwiseAbs().maxCoeff());
  }
  return r.status == sextant::icp::RegistrationStatus::kOk ? 0 : 2;
}
