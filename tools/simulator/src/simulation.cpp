#include "sextant/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sextant/imu_rates_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/wheel_ticks_t.hpp>

#include "sextant/sim/normal_sampler.hpp"

namespace sextant::sim {

namespace {

constexpr std::uint64_t kOdometryStream = 1;
constexpr std::uint64_t kCorruptionStream = 3;
constexpr std::uint64_t kEncoderStream = 4;
constexpr std::uint64_t kGyroStream = 5;
constexpr double kMaxSubstep = 0.005;  // [s] driver integration sub-step

std::string check_rate(double r, const char* field) {
  if (!(std::isfinite(r) && r > 0.0 && r <= 10000.0))
    return std::string("field '") + field + "' must be in (0, 10000] Hz";
  return "";
}

template <typename Msg>
void encode(Msg& msg, std::vector<std::uint8_t>& buf) {
  const int n = msg.getEncodedSize();
  buf.resize(static_cast<std::size_t>(n));
  msg.encode(buf.data(), 0, n);
}

// Garbles a payload the way a bad link or a buggy publisher would: truncation, a few flipped
// bytes, or random bytes of a random length.
void corrupt(std::vector<std::uint8_t>& buf, RandomStream& rng) {
  switch (rng.below(3)) {
    case 0:
      buf.resize(static_cast<std::size_t>(rng.below(buf.size())));
      break;
    case 1:
      for (int k = 0; k < 8; ++k)
        buf[static_cast<std::size_t>(rng.below(buf.size()))] ^=
            static_cast<std::uint8_t>(1 + rng.below(255));
      break;
    default: {
      buf.resize(static_cast<std::size_t>(1 + rng.below(2 * buf.size())));
      for (auto& b : buf) b = static_cast<std::uint8_t>(rng.below(256));
      break;
    }
  }
}

std::int64_t event_time(std::int64_t start, std::int64_t k, double rate) {
  return start + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / rate));
}

double loop_length(const std::vector<Eigen::Vector2d>& w) {
  double len = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) len += (w[(i + 1) % w.size()] - w[i]).norm();
  return len;
}

}  // namespace

std::string SimConfig::validate() const {
  if (start_utime < 0) return "field 'start_utime' must be >= 0";
  if (!(std::isfinite(duration) && duration >= 0.0))
    return "field 'duration' must be finite and >= 0";
  if (laps < 0) return "field 'laps' must be >= 0";
  if (!(std::isfinite(distance) && distance >= 0.0))
    return "field 'distance' must be finite and >= 0";
  if (duration == 0.0 && laps == 0 && distance == 0.0)
    return "fields 'duration', 'laps', 'distance' are all 0: nothing stops the run";
  if (duration > 1e7) return "field 'duration' must be <= 1e7 s";
  if (std::string e = check_rate(odom_rate, "odom_rate"); !e.empty()) return e;
  if (std::string e = check_rate(scan_rate, "scan_rate"); !e.empty()) return e;
  if (!(std::isfinite(start_still) && start_still >= 0.0))
    return "field 'start_still' must be finite and >= 0";
  if (!(corrupt_prob >= 0.0 && corrupt_prob <= 1.0))
    return "field 'corrupt_prob' must be in [0, 1]";
  if (!(std::isfinite(driver.speed) && driver.speed > 0.0 && driver.speed <= 10.0))
    return "field 'speed' must be in (0, 10] m/s";
  if (!(std::isfinite(driver.max_turn_rate) && driver.max_turn_rate > 0.0 &&
        driver.max_turn_rate <= 20.0))
    return "field 'max_turn_rate' must be in (0, 20] rad/s";
  if (!(std::isfinite(driver.k_heading) && driver.k_heading > 0.0))
    return "field 'k_heading' must be > 0";
  if (!(std::isfinite(driver.tolerance) && driver.tolerance > 0.0))
    return "field 'tolerance' must be > 0";
  if (std::string e = odom_noise.validate(); !e.empty()) return e;
  if (std::string e = lidar.validate(); !e.empty()) return e;
  if (std::string e = raycast.validate(); !e.empty()) return e;
  if (std::string e = encoders.validate(); !e.empty()) return e;
  if (std::string e = gyro.validate(); !e.empty()) return e;
  for (const std::string* s :
       {&lidar_channel, &odom_channel, &truth_channel, &ticks_channel, &imu_channel})
    if (s->empty()) return "channel names must not be empty";
  return "";
}

std::string run_simulation(const SimConfig& cfg, const map_io::GridMap& map,
                           const std::vector<Eigen::Vector2d>& waypoints, EventSink& sink,
                           SimStats& stats, std::vector<TruthSample>* truth,
                           const ProgressFn& progress) {
  if (std::string e = cfg.validate(); !e.empty()) return e;
  if (std::string e = map.validate(); !e.empty()) return "map: " + e;
  if (waypoints.size() < 2) return "waypoints: need at least 2";
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    if ((waypoints[(i + 1) % waypoints.size()] - waypoints[i]).norm() < 1e-6)
      return "waypoints " + std::to_string(i) + " and " +
             std::to_string((i + 1) % waypoints.size()) + " coincide";

  const grid_raycast::GridView view{map.cells.data(), map.width,    map.height,    map.resolution,
                                    map.origin_x,     map.origin_y, map.origin_yaw};
  auto occupied_at = [&](const Eigen::Vector3d& p) {
    const double c = std::cos(map.origin_yaw), s = std::sin(map.origin_yaw);
    const double gx = c * (p.x() - map.origin_x) + s * (p.y() - map.origin_y);
    const double gy = -s * (p.x() - map.origin_x) + c * (p.y() - map.origin_y);
    const int col = static_cast<int>(std::floor(gx / map.resolution));
    const int row = static_cast<int>(std::floor(gy / map.resolution));
    return map.contains(col, row) && map.at(col, row) >= cfg.raycast.occupied_threshold;
  };

  UnicycleDriver driver(cfg.driver, waypoints);
  if (occupied_at(driver.pose()))
    return "the start pose (first waypoint " + std::to_string(waypoints[0].x()) + ", " +
           std::to_string(waypoints[0].y()) + ") is inside an occupied cell";
  LidarModel lidar(cfg.lidar, cfg.raycast, cfg.seed);
  RandomStream odom_rng(cfg.seed, kOdometryStream);
  RandomStream corrupt_rng(cfg.seed, kCorruptionStream);
  RandomStream encoder_rng(cfg.seed, kEncoderStream);
  RandomStream gyro_rng(cfg.seed, kGyroStream);
  WheelEncoderModel encoders(cfg.encoders);

  stats = SimStats{};
  const double lap_length = loop_length(waypoints);
  auto fraction = [&](double t) {
    double f = 0.0;
    if (cfg.duration > 0) f = std::max(f, t / cfg.duration);
    if (cfg.distance > 0) f = std::max(f, driver.distance() / cfg.distance);
    // Laps: distance over the straight-line loop length (the driven path is a little longer).
    if (cfg.laps > 0) f = std::max(f, std::min(driver.distance() / (lap_length * cfg.laps), 0.999));
    return std::min(f, 1.0);
  };

  sextant::pose2d_t truth_msg{};
  truth_msg.frame = cfg.map_frame;
  truth_msg.child_frame = cfg.base_frame;
  sextant::odometry2d_t odom_msg{};
  odom_msg.frame = cfg.odom_frame;
  odom_msg.child_frame = cfg.base_frame;
  sextant::laser_scan_t scan_msg{};
  scan_msg.frame = cfg.laser_frame;
  scan_msg.angle_min = static_cast<float>(cfg.lidar.angle_min());
  scan_msg.angle_increment = static_cast<float>(cfg.lidar.angle_increment());
  scan_msg.range_min = static_cast<float>(cfg.lidar.range_min);
  scan_msg.range_max = static_cast<float>(cfg.lidar.range_max);
  scan_msg.nranges = cfg.lidar.beams;
  scan_msg.ranges.assign(static_cast<std::size_t>(cfg.lidar.beams), 0.0f);
  scan_msg.nintensities = 0;
  sextant::wheel_ticks_t ticks_msg{};
  ticks_msg.frame = cfg.base_frame;
  ticks_msg.counter_bits = static_cast<std::int8_t>(cfg.encoders.counter_bits);
  sextant::imu_rates_t imu_msg{};
  imu_msg.frame = cfg.imu_frame;
  imu_msg.has_accel = false;
  const double gyro_sigma = cfg.gyro.noise_density * std::sqrt(cfg.gyro.rate);
  std::vector<std::uint8_t> buf;

  Eigen::Vector3d odom_pose(0, 0, 0);
  Eigen::Vector3d last_odom_truth = driver.pose();
  std::int64_t k_odom = 0, k_scan = 0, k_ticks = 0, k_imu = 0;
  double gyro_turned = 0.0;  // [rad] true heading change since the previous gyro sample
  std::int64_t last_imu = cfg.start_utime;
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  std::int64_t now = cfg.start_utime;
  double last_report = -1.0;

  auto emit = [&](const std::string& channel, bool corruptible) -> std::string {
    if (corruptible && cfg.corrupt_prob > 0.0 && corrupt_rng.uniform() < cfg.corrupt_prob) {
      corrupt(buf, corrupt_rng);
      ++stats.corrupted_messages;
    }
    return sink.write(now, channel, buf);
  };

  while (true) {
    const std::int64_t t_odom = event_time(cfg.start_utime, k_odom, cfg.odom_rate);
    const std::int64_t t_scan = event_time(cfg.start_utime, k_scan, cfg.scan_rate);
    const std::int64_t t_ticks =
        cfg.encoders.enabled ? event_time(cfg.start_utime, k_ticks, cfg.encoders.rate) : kNever;
    const std::int64_t t_imu =
        cfg.gyro.enabled ? event_time(cfg.start_utime, k_imu, cfg.gyro.rate) : kNever;
    const std::int64_t next = std::min({t_odom, t_scan, t_ticks, t_imu});
    // Integrate the robot up to the event time.
    double remaining = static_cast<double>(next - now) * 1e-6;
    while (remaining > 0.0) {
      const double dt = std::min(remaining, kMaxSubstep);
      // Standing still for the first start_still seconds (sensors see no motion).
      const bool still =
          static_cast<double>(next - cfg.start_utime) * 1e-6 - remaining < cfg.start_still;
      if (!still) driver.step(dt);
      const double v = still ? 0.0 : driver.v(), omega = still ? 0.0 : driver.omega();
      if (cfg.encoders.enabled) encoders.advance(v, omega, dt, encoder_rng);
      gyro_turned += omega * dt;
      remaining -= dt;
    }
    now = next;
    const double t = static_cast<double>(now - cfg.start_utime) * 1e-6;
    const Eigen::Vector3d pose = driver.pose();

    if (now == t_odom || now == t_scan) {
      truth_msg.utime = now;
      truth_msg.x = pose.x();
      truth_msg.y = pose.y();
      truth_msg.theta = pose.z();
      encode(truth_msg, buf);
      if (std::string e = emit(cfg.truth_channel, false); !e.empty()) return e;
      ++stats.truth_messages;
      if (truth) truth->push_back({now, pose});
      if (occupied_at(pose)) ++stats.poses_in_obstacles;
    }

    if (now == t_odom) {
      const double dt = 1.0 / cfg.odom_rate;
      RtrMotion noisy;
      if (k_odom > 0) {
        noisy =
            sample_noisy_motion(cfg.odom_noise, decompose_motion(last_odom_truth, pose), odom_rng);
        odom_pose = compose_motion(odom_pose, noisy);
      }
      last_odom_truth = pose;
      odom_msg.utime = now;
      odom_msg.x = odom_pose.x();
      odom_msg.y = odom_pose.y();
      odom_msg.theta = odom_pose.z();
      odom_msg.v = noisy.trans / dt;
      odom_msg.omega = (noisy.rot1 + noisy.rot2) / dt;
      encode(odom_msg, buf);
      if (std::string e = emit(cfg.odom_channel, true); !e.empty()) return e;
      ++stats.odom_messages;
      ++k_odom;
    }
    if (now == t_scan) {
      lidar.scan(view, pose, scan_msg.ranges);
      scan_msg.utime = now;
      encode(scan_msg, buf);
      if (std::string e = emit(cfg.lidar_channel, true); !e.empty()) return e;
      ++stats.scan_messages;
      ++k_scan;
    }
    if (now == t_ticks) {
      ticks_msg.utime = now;
      ticks_msg.left = encoders.left_count();
      ticks_msg.right = encoders.right_count();
      encode(ticks_msg, buf);
      if (std::string e = emit(cfg.ticks_channel, true); !e.empty()) return e;
      ++stats.tick_messages;
      ++k_ticks;
    }
    if (now == t_imu) {
      imu_msg.utime = now;
      // The mean rate over the sample interval (a gyro's output is band-limited to it).
      const double interval = static_cast<double>(now - last_imu) * 1e-6;
      const double rate = interval > 0.0 ? gyro_turned / interval : driver.omega();
      imu_msg.gyro[2] = rate + cfg.gyro.bias + gyro_rng.normal(gyro_sigma);
      gyro_turned = 0.0;
      last_imu = now;
      encode(imu_msg, buf);
      if (std::string e = emit(cfg.imu_channel, true); !e.empty()) return e;
      ++stats.imu_messages;
      ++k_imu;
    }

    stats.sim_seconds = t;
    stats.distance = driver.distance();
    stats.laps = driver.laps();
    stats.final_truth = pose;
    stats.final_odom = odom_pose;
    stats.lidar = lidar.counters();
    const double f = fraction(t);
    if (progress && f - last_report >= 0.1) {
      progress(f, stats);
      last_report = f;
    }
    const bool done = (cfg.duration > 0 && t >= cfg.duration) ||
                      (cfg.distance > 0 && driver.distance() >= cfg.distance) ||
                      (cfg.laps > 0 && driver.laps() >= cfg.laps);
    if (done) break;
  }
  if (progress) progress(1.0, stats);
  return "";
}

}  // namespace sextant::sim
