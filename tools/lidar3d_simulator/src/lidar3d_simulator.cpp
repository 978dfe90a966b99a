#include "sextant/lidar3d_simulator/lidar3d_simulator.hpp"

#include <octomap/ScanGraph.h>

#include <cmath>
#include <numbers>

namespace sextant::lidar3d_simulator {

std::string LidarConfig::validate() const {
  if (rings < 1 || rings > 1024) return "rings must be in [1, 1024]";
  if (beams_per_ring < 1 || beams_per_ring > 100000) return "beams_per_ring must be in [1, 100000]";
  if (!(std::isfinite(vfov_min_deg) && vfov_min_deg >= -90.0)) return "vfov_min_deg must be >= -90";
  if (!(std::isfinite(vfov_max_deg) && vfov_max_deg <= 90.0 && vfov_max_deg >= vfov_min_deg))
    return "vfov_max_deg must be in [vfov_min_deg, 90]";
  if (!(std::isfinite(max_range) && max_range > 0.0)) return "max_range must be > 0";
  if (!(std::isfinite(range_noise_sigma) && range_noise_sigma >= 0.0))
    return "range_noise_sigma must be >= 0";
  return "";
}

Lidar3dSimulator::Lidar3dSimulator(const octomap::OcTree& world, const LidarConfig& config)
    : world_(world), config_(config), rng_(config.seed) {
  const double deg = std::numbers::pi / 180.0;
  for (int r = 0; r < config.rings; ++r) {
    const double el = config.rings == 1
                          ? 0.5 * (config.vfov_min_deg + config.vfov_max_deg) * deg
                          : (config.vfov_min_deg +
                             (config.vfov_max_deg - config.vfov_min_deg) * r / (config.rings - 1)) *
                                deg;
    for (int b = 0; b < config.beams_per_ring; ++b) {
      const double az = 2.0 * std::numbers::pi * b / config.beams_per_ring;
      directions_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                               std::sin(el));
    }
  }
}

std::size_t Lidar3dSimulator::scan(const SimPose& pose, std::vector<Eigen::Vector3f>& out) {
  out.clear();
  const Eigen::Matrix3d R = pose.orientation.normalized().toRotationMatrix();
  const octomap::point3d origin(static_cast<float>(pose.position.x()),
                                static_cast<float>(pose.position.y()),
                                static_cast<float>(pose.position.z()));
  std::normal_distribution<double> noise(0.0, config_.range_noise_sigma);
  for (const Eigen::Vector3d& ds : directions_) {
    const Eigen::Vector3d dw = R * ds;
    const octomap::point3d dir(static_cast<float>(dw.x()), static_cast<float>(dw.y()),
                               static_cast<float>(dw.z()));
    octomap::point3d end;
    // Unknown space is treated as free (ignoreUnknownCells): the world map has holes.
    if (!world_.castRay(origin, dir, end, true, config_.max_range)) continue;
    octomap::point3d hit;
    if (!world_.getRayIntersection(origin, dir, end, hit)) hit = end;
    Eigen::Vector3d pw(hit.x(), hit.y(), hit.z());
    if (config_.range_noise_sigma > 0.0) pw += dw * noise(rng_);
    out.push_back((R.transpose() * (pw - pose.position)).cast<float>());
  }
  return out.size();
}

std::vector<SimPose> poses_along_path(const std::vector<Eigen::Vector3d>& wp, int count,
                                      std::int64_t utime0, std::int64_t dt_us) {
  std::vector<SimPose> out;
  if (wp.empty() || count <= 0) return out;
  std::vector<double> cum(1, 0.0);
  for (std::size_t i = 1; i < wp.size(); ++i)
    cum.push_back(cum.back() + (wp[i] - wp[i - 1]).norm());
  const double total = cum.back();
  for (int k = 0; k < count; ++k) {
    const double s = count == 1 ? 0.0 : total * k / (count - 1);
    std::size_t seg = 0;
    while (seg + 2 < wp.size() && cum[seg + 1] < s) ++seg;
    SimPose p;
    p.utime = utime0 + k * dt_us;
    if (wp.size() == 1) {
      p.position = wp[0];
    } else {
      const double len = cum[seg + 1] - cum[seg];
      const double a = len > 0.0 ? (s - cum[seg]) / len : 0.0;
      p.position = wp[seg] + a * (wp[seg + 1] - wp[seg]);
      const Eigen::Vector3d d = wp[seg + 1] - wp[seg];
      p.orientation =
          Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Eigen::Vector3d::UnitZ()));
    }
    out.push_back(p);
  }
  return out;
}

std::string write_scan_graph(const std::string& path, const std::vector<SimPose>& poses,
                             const std::vector<std::vector<Eigen::Vector3f>>& scans) {
  if (poses.size() != scans.size()) return "poses and scans differ in count";
  octomap::ScanGraph graph;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    auto* pc = new octomap::Pointcloud();  // owned by the graph's ScanNode
    pc->reserve(scans[i].size());
    for (const Eigen::Vector3f& p : scans[i]) pc->push_back(p.x(), p.y(), p.z());
    const Eigen::Vector3d& t = poses[i].position;
    const Eigen::Quaterniond q = poses[i].orientation.normalized();
    graph.addNode(pc,
                  octomap::pose6d(
                      octomap::point3d(static_cast<float>(t.x()), static_cast<float>(t.y()),
                                       static_cast<float>(t.z())),
                      octomath::Quaternion(static_cast<float>(q.w()), static_cast<float>(q.x()),
                                           static_cast<float>(q.y()), static_cast<float>(q.z()))));
  }
  if (!graph.writeBinary(path)) return "cannot write " + path;
  return "";
}

}  // namespace sextant::lidar3d_simulator
