// sextant-register: registers a source cloud onto a target cloud (PCD, PLY, VTK) and prints
// target_T_source, the fit, and optionally the error against a reference transform.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "sextant/icp/registration.hpp"
#include "sextant/io/params.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "transform_file.hpp"

namespace {

constexpr const char* kProgram = "sextant-register";

constexpr const char* kAbout =
    R"(Registers <source> onto <target> by ICP and prints target_T_source (4x4, row-major) and the
fit. Clouds: .pcd (ascii/binary), .ply (ascii), .vtk (legacy ascii).
Exit status: 0 registered, 1 bad input (a cloud or transform file), 2 a command-line error,
3 registration failed (status printed).)";

struct Options {
  std::string target;
  std::string source;
  sextant::icp::IcpConfig icp;
  // Sets both IcpConfig epsilons (their defaults are equal).
  double epsilon = sextant::icp::IcpConfig{}.translation_epsilon;
  std::string init_file;
  std::string reference_file;
  int repeat = 1;
};

int bad(const std::string& what) {
  std::fprintf(stderr, "%s: %s (see --help)\n", kProgram, what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using sextant::icp::IcpMethod;
  using sextant::icp::RobustKernel;
  Options o;
  sextant::io::ParamTable table;
  table.add_positional("target", "the cloud registered onto", &o.target);
  table.add_positional("source", "the cloud moved onto <target>", &o.source);
  table.add_choice("method", "point-to-point (SVD) or point-to-plane (Gauss-Newton)", &o.icp.method,
                   {{"point", IcpMethod::kPointToPoint}, {"plane", IcpMethod::kPointToPlane}});
  table.add("max_corr", "correspondence gate [m]", &o.icp.max_correspondence_distance, 1e-6, 1e6);
  table.add("iterations", "iteration cap", &o.icp.max_iterations, 1, 1000000);
  table.add("epsilon", "stop when an increment moves < epsilon m and < epsilon rad", &o.epsilon,
            0.0, 1.0);
  table.add("voxel", "voxel-grid edge for both clouds, 0 = off [m]", &o.icp.voxel_size, 0.0, 100.0);
  table.add("min_range", "crop points nearer than this to the cloud origin [m]", &o.icp.min_range,
            0.0, 1e6);
  table.add("max_range", "crop points farther than this, 0 = off [m]", &o.icp.max_range, 0.0, 1e6);
  table.add_choice("kernel", "robust kernel (gm: Geman-McClure)", &o.icp.kernel,
                   {{"none", RobustKernel::kNone},
                    {"huber", RobustKernel::kHuber},
                    {"cauchy", RobustKernel::kCauchy},
                    {"gm", RobustKernel::kGemanMcClure}});
  table.add("kernel_scale", "kernel scale [m]", &o.icp.kernel_scale, 1e-6, 1e6);
  table.add("normals", "neighbours per target normal", &o.icp.normal_neighbors, 3, 32);
  table.add("coarse",
            "coarse-to-fine: every n-th source point until a step moves less than "
            "IcpConfig::coarse_translation and coarse_rotation, then all points; 1 = off",
            &o.icp.coarse_stride, std::size_t{1}, std::size_t{1024});
  table.add("init", "initial guess, 4x4 row-major text (empty: identity)", &o.init_file);
  table.add("reference", "print the error of the result against this 4x4 transform",
            &o.reference_file);
  table.add("repeat", "run this many times and report the mean time", &o.repeat, 1, 1000000);
  sextant::io::parse_command_line_or_exit(table, argc, argv, kProgram, kAbout);
  sextant::icp::IcpConfig cfg = o.icp;
  cfg.translation_epsilon = cfg.rotation_epsilon = o.epsilon;
  if (auto e = cfg.validate(); !e.empty()) {
    std::fprintf(stderr, "%s: command line: %s (see --help)\n", kProgram, e.c_str());
    return 2;
  }
  sextant::pointcloud_io::PointCloud target, source;
  if (auto e = sextant::pointcloud_io::read_point_cloud(o.target, target); !e.empty())
    return bad(e);
  if (auto e = sextant::pointcloud_io::read_point_cloud(o.source, source); !e.empty())
    return bad(e);
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity(), ref = Eigen::Isometry3d::Identity();
  if (!o.init_file.empty()) {
    if (auto e = sextant::icp_tools::read_transform(o.init_file, init); !e.empty()) return bad(e);
  }
  if (!o.reference_file.empty()) {
    if (auto e = sextant::icp_tools::read_transform(o.reference_file, ref); !e.empty())
      return bad(e);
  }
  cfg.max_points = std::max<std::size_t>({target.points.size(), source.points.size(), 1});
  if (auto e = cfg.validate(); !e.empty()) return bad("config: " + e);
  sextant::icp::Registration<3> reg(cfg);
  using Clock = std::chrono::steady_clock;
  double total_ms = 0.0;
  sextant::icp::RegistrationResult<3> r;
  for (int k = 0; k < o.repeat; ++k) {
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
              total_ms / o.repeat, o.repeat);
  if (!o.reference_file.empty()) {
    const auto e = sextant::icp_tools::pose_error(ref, r.transform);
    std::printf("error vs %s: translation %.4f m rotation %.4f deg max|entry diff| %.2e\n",
                o.reference_file.c_str(), e.translation, e.rotation * 180.0 / M_PI,
                (ref.matrix() - r.transform.matrix()).cwiseAbs().maxCoeff());
  }
  return r.status == sextant::icp::RegistrationStatus::kOk ? 0 : 3;
}
