// sextant-odometry: wheel-encoder odometry (+ gyro heading fusion) as a daemon:
// WHEEL_TICKS (wheel_ticks_t) + IMU (imu_rates_t) in, ODOMETRY (odometry2d_t) out.
// See odometry_pipeline.hpp for the behaviour and README.md for channels and parameters.
#include "sextant/odometry/odometry_config.hpp"
#include "sextant/odometry/odometry_pipeline.hpp"
#include "sextant/runtime/daemon.hpp"

int main(int argc, char** argv) {
  sextant::odometry::OdometryConfig cfg;
  sextant::io::ParamTable params;
  sextant::odometry::add_odometry_params(params, cfg);
  sextant::runtime::Daemon daemon("odometry", params);
  daemon.set_description(
      "Differential-drive wheel odometry: encoder counts (+ gyro yaw rate) in, odometry2d_t with\n"
      "covariance out; implausible samples are rejected and counted in the status.");
  if (auto rc = daemon.configure(argc, argv, [&] { return cfg.validate(); })) return *rc;
  sextant::odometry::OdometryPipeline pipeline(cfg);
  pipeline.attach(daemon);
  return daemon.run();
}
