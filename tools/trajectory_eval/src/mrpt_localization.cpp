#include "sextant/trajectory_eval/mrpt_localization.hpp"

#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/CPointsMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFParticles.h>
#include <mrpt/random.h>
#include <mrpt/slam/CMonteCarloLocalization2D.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

namespace sextant::trajectory_eval {
namespace pf = particle_filter;

namespace {
constexpr double kPi = 3.14159265358979323846;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The scan as MRPT's observation, with our beam selection (ParticleFilter::select_beams: the
// valid beams, every (valid / take)-th); nullptr if no beam is valid.
mrpt::obs::CObservation2DRangeScan::Ptr make_scan(const MrptLocalizerConfig& cfg,
                                                  std::span<const float> ranges, double angle_min,
                                                  double angle_increment, double range_min,
                                                  double range_max) {
  const std::size_t n = ranges.size();
  auto valid = [&](float r) {
    return std::isfinite(r) && r >= range_min && r < range_max && r < cfg.measurement.z_range;
  };
  int nvalid = 0;
  for (const float r : ranges) nvalid += valid(r) ? 1 : 0;
  if (nvalid == 0 || n < 2) return nullptr;
  auto scan = mrpt::obs::CObservation2DRangeScan::Create();
  scan->resizeScan(n);
  // MRPT's rays are symmetric about the sensor's x axis over `aperture` (right to left): the
  // sensor yaw carries the offset of the scan's middle.
  const double aperture = static_cast<double>(n - 1) * std::abs(angle_increment);
  scan->aperture = static_cast<float>(aperture);
  scan->rightToLeft = angle_increment > 0.0;
  scan->maxRange = static_cast<float>(range_max);
  const double mid = angle_min + 0.5 * static_cast<double>(n - 1) * angle_increment;
  scan->sensorPose = mrpt::poses::CPose3D(cfg.laser_pose.x, cfg.laser_pose.y, 0.0,
                                          cfg.laser_pose.theta + mid, 0.0, 0.0);
  const int take = std::min(nvalid, cfg.max_beams);
  const double stride = static_cast<double>(nvalid) / take;
  int seen = 0, out = 0;
  double next = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const float r = ranges[i];
    bool use = false;
    if (valid(r)) {
      if (out < take && seen >= static_cast<int>(next)) {
        use = true;
        ++out;
        next += stride;
      }
      ++seen;
    }
    scan->setScanRange(i, std::isfinite(r) ? r : 0.0f);
    scan->setScanRangeValidity(i, use);
  }
  // The likelihood field scores the scan's cached points map. Built by the likelihood itself it
  // would keep points at least half a cell apart and drop every valid point that follows an
  // invalid reading (CPointsMap's 2D-scan insertion), i.e. all but the first of our selection:
  // built here first, without the spacing filter, the scored points are exactly our beams.
  mrpt::maps::CPointsMap::TInsertionOptions opts;
  opts.minDistBetweenLaserPoints = 0.0f;
  opts.isPlanarMap = true;
  scan->buildAuxPointsMap<mrpt::maps::CPointsMap>(&opts);
  return scan;
}
}  // namespace

MrptLocalizerConfig mrpt_config_from(const pf::ParticleFilterConfig& c, MrptMotionModel model) {
  MrptLocalizerConfig m;
  m.particles = c.max_particles;
  m.max_beams = c.max_beams;
  m.measurement = c.measurement;
  m.motion = c.motion;
  m.motion_model = model;
  m.ess_fraction = c.resample_ess_fraction;
  m.laser_pose = c.laser_pose;
  m.seed = c.seed;
  return m;
}

struct MrptLocalizer::Impl {
  MrptLocalizerConfig cfg;
  double origin_x = 0.0, origin_y = 0.0;  // our map frame = MRPT's + origin
  std::shared_ptr<mrpt::maps::COccupancyGridMap2D> grid;
  mrpt::slam::CMonteCarloLocalization2D pdf;
  mrpt::bayes::CParticleFilter filter;
  mrpt::obs::CActionRobotMovement2D::TMotionModelOptions motion;
  int scored_points = 0;
};

MrptLocalizer::MrptLocalizer(const MrptLocalizerConfig& config, const pf::GridView& map)
    : impl_(std::make_unique<Impl>()) {
  if (!map.valid()) throw std::invalid_argument("MrptLocalizer: empty or invalid map");
  if (config.particles < 1) throw std::invalid_argument("MrptLocalizer: particles must be >= 1");
  if (config.max_beams < 1) throw std::invalid_argument("MrptLocalizer: max_beams must be >= 1");
  if (config.thrun_samples < 1)
    throw std::invalid_argument("MrptLocalizer: thrun_samples must be >= 1");
  if (const std::string e = config.measurement.validate(); !e.empty()) {
    throw std::invalid_argument("MrptLocalizer: " + e);
  }
  Impl& m = *impl_;
  m.cfg = config;
  m.origin_x = map.origin_x;
  m.origin_y = map.origin_y;
  mrpt::random::getRandomGenerator().randomize(static_cast<std::uint32_t>(config.seed));

  // MRPT rounds the bounds to whole cells: a grid at (0, 0) keeps our cell (col, row) at MRPT's
  // (col, row) exactly; poses are shifted by the origin on the way in and out.
  const float res = static_cast<float>(map.resolution);
  m.grid = std::make_shared<mrpt::maps::COccupancyGridMap2D>(
      0.0f, res * static_cast<float>(map.width), 0.0f, res * static_cast<float>(map.height), res);
  if (m.grid->getSizeX() != static_cast<unsigned>(map.width) ||
      m.grid->getSizeY() != static_cast<unsigned>(map.height)) {
    throw std::invalid_argument("MrptLocalizer: COccupancyGridMap2D did not keep the grid's size");
  }
  for (int r = 0; r < map.height; ++r) {
    for (int c = 0; c < map.width; ++c) {
      const int v = map.cells[static_cast<std::size_t>(r) * static_cast<std::size_t>(map.width) +
                              static_cast<std::size_t>(c)];
      // MRPT cell values are p(free): below 0.5 is an obstacle for the likelihood field.
      const float p_free =
          v < 0 ? 0.5f : (v >= config.measurement.occupied_threshold ? 0.0f : 1.0f);
      m.grid->setCell(c, r, p_free);
    }
  }
  auto& lo = m.grid->likelihoodOptions;
  const auto& mc = config.measurement;
  lo.likelihoodMethod = mrpt::maps::COccupancyGridMap2D::lmLikelihoodField_Thrun;
  lo.LF_stdHit = static_cast<float>(mc.sigma_hit);
  lo.LF_zHit = static_cast<float>(mc.z_hit / (std::sqrt(2.0 * kPi) * mc.sigma_hit));
  lo.LF_zRandom = static_cast<float>(mc.z_rand);
  lo.LF_maxRange = static_cast<float>(mc.z_range);
  lo.LF_maxCorrsDistance = static_cast<float>(mc.max_distance);
  lo.LF_decimation = 1;  // the beams are selected before (our selection)
  lo.LF_useSquareDist = false;
  lo.LF_alternateAverageMethod = false;  // product of the beam likelihoods
  lo.enableLikelihoodCache = true;

  m.pdf.options.metricMap = m.grid;
  auto& po = m.filter.m_options;
  po.PF_algorithm = mrpt::bayes::CParticleFilter::pfStandardProposal;
  // MRPT's default is prMultinomial; systematic is the scheme our filter uses (table 4.4).
  po.resamplingMethod = mrpt::bayes::CParticleFilter::prSystematic;
  po.adaptiveSampleSize = false;
  po.BETA = config.ess_fraction;
  po.sampleSize = static_cast<unsigned>(config.particles);

  auto& mo = m.motion;
  if (config.motion_model == MrptMotionModel::kGaussian) {
    // std x, y = minStdXY + a1 |d| + a2 |dphi|, std phi = minStdPHI + a3 |d| + a4 |dphi|: ours for
    // a pure translation (trans std sqrt(alpha3) d, heading sqrt(2 alpha2) d from rot1 and rot2)
    // and a turn in place (rot2 std sqrt(alpha1) |dphi|, trans sqrt(alpha4) |dphi|).
    mo.modelSelection = mrpt::obs::CActionRobotMovement2D::mmGaussian;
    mo.gaussianModel.a1 = std::sqrt(config.motion.alpha3);
    mo.gaussianModel.a2 = std::sqrt(config.motion.alpha4);
    mo.gaussianModel.a3 = std::sqrt(2.0 * config.motion.alpha2);
    mo.gaussianModel.a4 = std::sqrt(config.motion.alpha1);
    mo.gaussianModel.minStdXY = config.motion.min_translation_std;
    mo.gaussianModel.minStdPHI = config.motion.min_rotation_std;
  } else if (config.motion_model ==
             MrptMotionModel::kThrunMrptNoise) {  // TOptions_ThrunModel's own noise
    mo.modelSelection = mrpt::obs::CActionRobotMovement2D::mmThrun;
    mo.thrunModel.nParticlesCount = static_cast<std::uint32_t>(config.thrun_samples);
  } else {
    mo.modelSelection = mrpt::obs::CActionRobotMovement2D::mmThrun;
    mo.thrunModel.nParticlesCount = static_cast<std::uint32_t>(config.thrun_samples);
    mo.thrunModel.alfa1_rot_rot = static_cast<float>(std::sqrt(config.motion.alpha1));
    mo.thrunModel.alfa2_rot_trans = static_cast<float>(std::sqrt(config.motion.alpha2));
    mo.thrunModel.alfa3_trans_trans = static_cast<float>(std::sqrt(config.motion.alpha3));
    mo.thrunModel.alfa4_trans_rot = static_cast<float>(std::sqrt(config.motion.alpha4));
    mo.thrunModel.additional_std_XY = static_cast<float>(config.motion.min_translation_std);
    mo.thrunModel.additional_std_phi = static_cast<float>(config.motion.min_rotation_std);
  }
  init_gaussian({}, Eigen::Matrix3d::Zero());
}

MrptLocalizer::~MrptLocalizer() = default;

void MrptLocalizer::init_gaussian(const pf::Pose2& mean, const Eigen::Matrix3d& covariance) {
  Impl& m = *impl_;
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  // A singular covariance (e.g. zero: every particle at the mean) has no Cholesky factor: its
  // diagonal's square roots then.
  const Eigen::Matrix3d l =
      llt.info() == Eigen::Success
          ? Eigen::Matrix3d(llt.matrixL())
          : Eigen::Matrix3d(covariance.diagonal().cwiseMax(0.0).cwiseSqrt().asDiagonal());
  auto& rng = mrpt::random::getRandomGenerator();
  m.pdf.m_particles.resize(static_cast<std::size_t>(m.cfg.particles));
  const double logw = -std::log(static_cast<double>(m.cfg.particles));
  for (auto& p : m.pdf.m_particles) {
    const Eigen::Vector3d g(rng.drawGaussian1D_normalized(), rng.drawGaussian1D_normalized(),
                            rng.drawGaussian1D_normalized());
    const Eigen::Vector3d d = l * g;
    p.d.x = mean.x + d.x() - m.origin_x;
    p.d.y = mean.y + d.y() - m.origin_y;
    p.d.phi = pf::wrap_angle(mean.theta + d.z());
    p.log_w = logw;
  }
}

void MrptLocalizer::update(const pf::Pose2& inc, std::span<const float> ranges, double angle_min,
                           double angle_increment, double range_min, double range_max) {
  Impl& m = *impl_;
  mrpt::obs::CActionRobotMovement2D act;
  act.computeFromOdometry(mrpt::poses::CPose2D(inc.x, inc.y, inc.theta), m.motion);
  if (m.cfg.motion_model == MrptMotionModel::kThrun ||
      m.cfg.motion_model == MrptMotionModel::kThrunMrptNoise) {
    // drawSingleSample() picks the sample where the running sum of exp(log_w) passes a uniform
    // draw in [0, 1): with log_w = 0 that is always the first one.
    if (auto* set = dynamic_cast<mrpt::poses::CPosePDFParticles*>(act.poseChange.get());
        set != nullptr) {
      const double logw = -std::log(static_cast<double>(set->m_particles.size()));
      for (auto& p : set->m_particles) p.log_w = logw;
    }
  }
  mrpt::obs::CActionCollection actions;
  actions.insert(act);

  mrpt::obs::CSensoryFrame frame;
  m.scored_points = 0;
  if (auto scan = make_scan(m.cfg, ranges, angle_min, angle_increment, range_min, range_max))
    frame.insert(scan);
  m.filter.executeOn(m.pdf, &actions, frame.size() > 0 ? &frame : nullptr);
  if (frame.size() > 0) {
    const auto* scan = dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(
        frame.getObservationByIndex(0).get());
    if (scan != nullptr) {
      if (const auto* pts = scan->getAuxPointsMap<mrpt::maps::CPointsMap>(); pts != nullptr) {
        m.scored_points = static_cast<int>(pts->size());
      }
    }
  }
}

pf::Pose2 MrptLocalizer::mean() const {
  mrpt::poses::CPose2D p;
  impl_->pdf.getMean(p);
  return {p.x() + impl_->origin_x, p.y() + impl_->origin_y, pf::wrap_angle(p.phi())};
}

int MrptLocalizer::last_scored_points() const { return impl_->scored_points; }

std::vector<pf::Pose2> MrptLocalizer::particles() const {
  std::vector<pf::Pose2> out;
  for (const auto& p : impl_->pdf.m_particles) {
    out.push_back({p.d.x + impl_->origin_x, p.d.y + impl_->origin_y, p.d.phi});
  }
  return out;
}

double MrptLocalizer::log_likelihood(const pf::Pose2& pose, std::span<const float> ranges,
                                     double angle_min, double angle_increment, double range_min,
                                     double range_max) const {
  const auto scan = make_scan(impl_->cfg, ranges, angle_min, angle_increment, range_min, range_max);
  if (!scan) return 0.0;
  const mrpt::poses::CPose2D p(pose.x - impl_->origin_x, pose.y - impl_->origin_y, pose.theta);
  return impl_->grid->computeObservationLikelihood(*scan, mrpt::poses::CPose3D(p));
}

int MrptLocalizer::particle_count() const {
  return static_cast<int>(impl_->pdf.m_particles.size());
}

std::vector<OfflineStep> run_offline_mrpt(const RadishRun& run, const pf::GridView& map,
                                          const OfflineOptions& o, MrptMotionModel model) {
  if (!o.flaser_odometry) throw std::invalid_argument("run_offline_mrpt: FLASER odometry only");
  if (o.global_init || o.cut_at_update)
    throw std::invalid_argument("run_offline_mrpt: tracking only");
  pf::ParticleFilterConfig cfg = o.filter;
  cfg.laser_pose = {run.laser_offset_x, 0.0, 0.0};
  MrptLocalizer f(mrpt_config_from(cfg, model), map);
  f.init_gaussian(o.init_pose, o.init_cov);
  std::vector<OfflineStep> steps;
  const auto& scans = run.raw.front_scans;
  bool have_ref = false;
  pf::Pose2 ref_odom, mean;
  std::int64_t last_update = 0;
  std::size_t updates = 0;
  for (const LogEvent& ev : run.events) {
    if (!ev.is_scan || ev.index < o.start_scan) continue;
    const auto& s = scans[ev.index];
    const pf::Pose2 odom{s.robot_pose.x, s.robot_pose.y, s.robot_pose.theta};
    if (!odom.finite()) continue;
    if (!have_ref) {
      ref_odom = odom;
      have_ref = true;
    }
    const pf::Pose2 rel = pf::between(ref_odom, odom);
    // The rule of ParticleFilter::update(): moved update_min_d / update_min_a since the last
    // update, or update_max_interval passed (the first scan always updates).
    const bool stale = updates == 0 || (cfg.update_max_interval > 0.0 &&
                                        static_cast<double>(ev.utime - last_update) >=
                                            1e6 * cfg.update_max_interval);
    OfflineStep st;
    st.scan = ev.index;
    st.utime = ev.utime;
    if (stale || std::hypot(rel.x, rel.y) >= cfg.update_min_d ||
        std::abs(rel.theta) >= cfg.update_min_a) {
      const double t0 = thread_cpu_seconds();
      f.update(rel, s.ranges, s.angle_min, s.angle_increment, 0.0, s.max_range);
      mean = f.mean();
      const double t1 = thread_cpu_seconds();
      ref_odom = odom;
      last_update = ev.utime;
      ++updates;
      st.updated = true;
      st.cpu_seconds = t1 - t0;
      st.pose = mean;
    } else {
      st.pose = pf::compose(mean, rel);
    }
    st.particles = f.particle_count();
    st.updates = updates;
    steps.push_back(st);
    if (o.max_updates > 0 && updates >= o.max_updates) break;
  }
  return steps;
}

}  // namespace sextant::trajectory_eval
