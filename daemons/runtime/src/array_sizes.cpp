#include "sextant/runtime/array_sizes.hpp"

#include <sextant/ball_detections_t.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/octomap_t.hpp>
#include <sextant/particle_set_t.hpp>
#include <sextant/point_cloud_t.hpp>

namespace sextant::runtime {
namespace {
// Shrinks only: after a successful decode the array holds at least `count` elements.
template <class Vec>
void fit(Vec& v, long count) noexcept {
  const auto n = static_cast<typename Vec::size_type>(count < 0 ? 0 : count);
  if (v.size() > n) v.erase(v.begin() + static_cast<typename Vec::difference_type>(n), v.end());
}
}  // namespace

void fit_array_sizes(sextant::ball_detections_t& m) noexcept { fit(m.detections, m.ndetections); }
void fit_array_sizes(sextant::daemon_status_t& m) noexcept { fit(m.channels, m.nchannels); }
void fit_array_sizes(sextant::image_t& m) noexcept { fit(m.data, m.size); }
void fit_array_sizes(sextant::laser_scan_t& m) noexcept {
  fit(m.ranges, m.nranges);
  fit(m.intensities, m.nintensities);
}
void fit_array_sizes(sextant::occupancy_grid_t& m) noexcept { fit(m.data, m.data_size); }
void fit_array_sizes(sextant::octomap_t& m) noexcept { fit(m.data, m.size); }
void fit_array_sizes(sextant::particle_set_t& m) noexcept {
  fit(m.x, m.nparticles);
  fit(m.y, m.nparticles);
  fit(m.theta, m.nparticles);
  fit(m.weight, m.nparticles);
}
void fit_array_sizes(sextant::point_cloud_t& m) noexcept {
  fit(m.points, m.npoints);
  fit(m.intensities, m.nintensities);
}

}  // namespace sextant::runtime
