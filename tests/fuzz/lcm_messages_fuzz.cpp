// Every lcmtypes message through the runtime's decode path: wire_guard's structural check, the
// DecodePool, the generated decode() and fit_array_sizes(), in a daemon subscription's own
// message object (detail::TypedSubscription, what Daemon::subscribe() creates).
//
// Input: [type selector][first payload length, 2 bytes big-endian][payload 1][payload 2].
// Selector % 17 picks the type; with bit 0x80 clear the harness writes the type's fingerprint
// over each payload's first 8 bytes (so the fuzzer spends its time past the hash check).
// Both payloads are decoded in turn into the SAME subscription (message reuse, as a daemon
// does); payload 2 is also decoded into a fresh one.
// Checks, for every payload the guard and decode accept:
//  * every variable-length array is exactly as long as its count (no stale elements);
//  * the message encodes to exactly the payload's size, and decode(encode(m)) re-encodes to
//    the same bytes (what a daemon republishes is what it understood);
//  * payload 2 decodes to the same message in the reused and in the fresh subscription.
#include <cstdint>
#include <cstring>
#include <sextant/ball_detection_t.hpp>
#include <sextant/ball_detections_t.hpp>
#include <sextant/channel_stats_t.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/imu_rates_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/octomap_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/particle_set_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sextant/scan_registration_t.hpp>
#include <sextant/track_state_t.hpp>
#include <sextant/wheel_ticks_t.hpp>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "sextant/runtime/daemon.hpp"

namespace {

using sextant::runtime::detail::TypedSubscription;

// Arrays as long as their counts (fit_array_sizes' promise); true for types without arrays.
template <class Msg>
bool sizes_fit(const Msg&) {
  return true;
}
bool sizes_fit(const sextant::ball_detections_t& m) {
  return m.detections.size() == std::size_t(m.ndetections);
}
bool sizes_fit(const sextant::daemon_status_t& m) {
  return m.channels.size() == std::size_t(m.nchannels);
}
bool sizes_fit(const sextant::image_t& m) { return m.data.size() == std::size_t(m.size); }
bool sizes_fit(const sextant::laser_scan_t& m) {
  return m.ranges.size() == std::size_t(m.nranges) &&
         m.intensities.size() == std::size_t(m.nintensities);
}
bool sizes_fit(const sextant::occupancy_grid_t& m) {
  return m.data.size() == std::size_t(m.data_size);
}
bool sizes_fit(const sextant::octomap_t& m) { return m.data.size() == std::size_t(m.size); }
bool sizes_fit(const sextant::particle_set_t& m) {
  const auto n = std::size_t(m.nparticles);
  return m.x.size() == n && m.y.size() == n && m.theta.size() == n && m.weight.size() == n;
}
bool sizes_fit(const sextant::point_cloud_t& m) {
  if (m.points.size() != std::size_t(m.npoints) ||
      m.intensities.size() != std::size_t(m.nintensities))
    return false;
  for (const auto& p : m.points)
    if (p.size() != 3) return false;
  return true;
}

template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m.getEncodedSize()));
  const int n = m.encode(out.data(), 0, static_cast<int>(out.size()));
  SEXTANT_FUZZ_CHECK(n == static_cast<int>(out.size()),
                     std::string(Msg::getTypeName()) + ": encode() wrote " + std::to_string(n) +
                         " bytes, getEncodedSize() said " + std::to_string(out.size()));
  return out;
}

// Checks one accepted message; returns its encoding.
template <class Msg>
std::vector<std::uint8_t> check_accepted(const Msg& m, std::size_t payload_size) {
  const std::string type = Msg::getTypeName();
  SEXTANT_FUZZ_CHECK(sizes_fit(m), type + ": an array is not as long as its count");
  std::vector<std::uint8_t> a = encode(m);
  SEXTANT_FUZZ_CHECK(a.size() == payload_size,
                     type + ": re-encoding has " + std::to_string(a.size()) +
                         " bytes, the payload " + std::to_string(payload_size));
  Msg again{};
  SEXTANT_FUZZ_CHECK(
      again.decode(a.data(), 0, static_cast<int>(a.size())) == static_cast<int>(a.size()),
      type + ": its own encoding does not decode");
  SEXTANT_FUZZ_CHECK(encode(again) == a, type + ": decode(encode(m)) re-encodes differently");
  return a;
}

template <class Msg>
void run(std::uint8_t selector, std::vector<std::uint8_t>& p1, std::vector<std::uint8_t>& p2) {
  if ((selector & 0x80) == 0) {
    const std::int64_t hash = Msg::getHash();
    for (auto* p : {&p1, &p2})
      if (p->size() >= 8)
        for (int i = 0; i < 8; ++i)
          (*p)[std::size_t(i)] = std::uint8_t(std::uint64_t(hash) >> (56 - 8 * i));
  }
  std::vector<std::uint8_t> seen;
  auto keep = [&seen](const Msg& m) { seen = encode(m); };
  TypedSubscription<Msg, decltype(keep)> reused(keep);
  std::string error;
  const sextant::runtime::Event ev{"FUZZ", 0, 0};

  if (reused.decode(p1.data(), static_cast<int>(p1.size()))) {
    (void)check_accepted(reused.message(), p1.size());
    (void)reused.handle(ev, error);
  }
  const bool ok_reused = reused.decode(p2.data(), static_cast<int>(p2.size()));
  TypedSubscription<Msg, decltype(keep)> fresh(keep);
  const bool ok_fresh = fresh.decode(p2.data(), static_cast<int>(p2.size()));
  SEXTANT_FUZZ_CHECK(ok_reused == ok_fresh, std::string(Msg::getTypeName()) +
                                                ": acceptance depends on the previous message");
  if (ok_reused) {
    const auto a = check_accepted(reused.message(), p2.size());
    const auto b = check_accepted(fresh.message(), p2.size());
    SEXTANT_FUZZ_CHECK(a == b, std::string(Msg::getTypeName()) +
                                   ": a reused message decodes differently from a fresh one");
    (void)reused.handle(ev, error);
    SEXTANT_FUZZ_CHECK(seen == a, "the handler saw another message than the one decoded");
  }
}

using Runner = void (*)(std::uint8_t, std::vector<std::uint8_t>&, std::vector<std::uint8_t>&);
constexpr Runner kRunners[] = {
    &run<sextant::ball_detection_t>,
    &run<sextant::ball_detections_t>,
    &run<sextant::channel_stats_t>,
    &run<sextant::daemon_status_t>,
    &run<sextant::image_t>,
    &run<sextant::imu_rates_t>,
    &run<sextant::laser_scan_t>,
    &run<sextant::occupancy_grid_t>,
    &run<sextant::octomap_t>,
    &run<sextant::odometry2d_t>,
    &run<sextant::particle_set_t>,
    &run<sextant::point_cloud_t>,
    &run<sextant::pose2d_t>,
    &run<sextant::pose3d_t>,
    &run<sextant::scan_registration_t>,
    &run<sextant::track_state_t>,
    &run<sextant::wheel_ticks_t>,
};
constexpr std::size_t kTypes = sizeof(kRunners) / sizeof(kRunners[0]);
static_assert(kTypes == 17, "one runner per lcmtypes/*.lcm");

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3 || size > (1u << 20)) return 0;
  const std::uint8_t selector = data[0];
  const std::size_t n1 = std::min<std::size_t>((std::size_t(data[1]) << 8) | data[2], size - 3);
  std::vector<std::uint8_t> p1(data + 3, data + 3 + n1);
  std::vector<std::uint8_t> p2(data + 3 + n1, data + size);
  kRunners[selector % kTypes](selector, p1, p2);
  return 0;
}
