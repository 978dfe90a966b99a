// wire_guard: every sextant layout accepts exactly the real encodings (random messages from the
// generated code are the oracle), rejects every truncation, extension and corrupted count, and
// a corrupted count never reaches the generated decoder's resize().
#include <gtest/gtest.h>

#include <random>
#include <sextant/allocation_counter/allocation_counter.hpp>
#include <sextant/ball_detections_t.hpp>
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
#include <sextant/runtime/daemon.hpp>
#include <sextant/runtime/wire_guard.hpp>
#include <sextant/scan_registration_t.hpp>
#include <sextant/track_state_t.hpp>
#include <sextant/wheel_ticks_t.hpp>

#include "runtime_test_support.hpp"

namespace rt = sextant::runtime;
using rt::testing::encode;

namespace {

using Rng = std::mt19937_64;

std::string rand_string(Rng& rng) {
  std::string s;
  for (std::size_t k = rng() % 12; k > 0; --k) s += static_cast<char>('a' + rng() % 26);
  return s;
}
int rand_count(Rng& rng) { return static_cast<int>(rng() % 20); }

template <class V>
void resize(V& v, int n) {
  v.resize(static_cast<std::size_t>(n));
}

// Random variable-size content per type (scalar values do not change the layout).
void fill(sextant::laser_scan_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.nranges = rand_count(r);
  resize(m.ranges, m.nranges);
  m.nintensities = rand_count(r);
  resize(m.intensities, m.nintensities);
}
void fill(sextant::ball_detections_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.ndetections = rand_count(r);
  resize(m.detections, m.ndetections);
}
void fill(sextant::daemon_status_t& m, Rng& r) {
  m.name = rand_string(r);
  m.nchannels = rand_count(r);
  resize(m.channels, m.nchannels);
  for (auto& c : m.channels) c.channel = rand_string(r);
  m.last_error = rand_string(r);
  m.detail = rand_string(r);
}
void fill(sextant::image_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.size = rand_count(r) * 7;
  resize(m.data, m.size);
}
void fill(sextant::occupancy_grid_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.data_size = rand_count(r);
  resize(m.data, m.data_size);
}
void fill(sextant::octomap_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.size = rand_count(r);
  resize(m.data, m.size);
}
void fill(sextant::particle_set_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.nparticles = rand_count(r);
  resize(m.x, m.nparticles);
  resize(m.y, m.nparticles);
  resize(m.theta, m.nparticles);
  resize(m.weight, m.nparticles);
}
void fill(sextant::point_cloud_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.npoints = rand_count(r);
  m.points.assign(static_cast<std::size_t>(m.npoints), std::vector<float>(3, 1.0f));
  m.nintensities = rand_count(r);
  resize(m.intensities, m.nintensities);
}
void fill(sextant::odometry2d_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.child_frame = rand_string(r);
}
void fill(sextant::pose2d_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.child_frame = rand_string(r);
}
void fill(sextant::pose3d_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.child_frame = rand_string(r);
}
void fill(sextant::scan_registration_t& m, Rng& r) { m.frame = rand_string(r); }
void fill(sextant::wheel_ticks_t& m, Rng& r) { m.frame = rand_string(r); }
void fill(sextant::imu_rates_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.has_accel = (r() & 1) != 0;
}
void fill(sextant::track_state_t& m, Rng& r) {
  m.frame = rand_string(r);
  m.units = rand_string(r);
}

template <class Msg>
void check_layout() {
  const char* layout = rt::WireLayout<Msg>::value;
  ASSERT_NE(layout, nullptr) << Msg::getTypeName();
  Rng rng(31);
  for (int trial = 0; trial < 100; ++trial) {
    Msg m{};
    fill(m, rng);
    const auto buf = encode(m);
    const long n = static_cast<long>(buf.size());
    ASSERT_EQ(rt::wire_walk(layout, buf.data(), n), n) << Msg::getTypeName();
    for (long cut = 0; cut < n; ++cut) ASSERT_FALSE(rt::wire_ok(layout, buf.data(), cut)) << cut;
    auto longer = buf;
    longer.push_back(0);
    ASSERT_FALSE(rt::wire_ok(layout, longer.data(), n + 1));
  }
}

}  // namespace

TEST(RuntimeWireGuard, LayoutsMatchTheGeneratedEncodings) {
  check_layout<sextant::laser_scan_t>();
  check_layout<sextant::ball_detections_t>();
  check_layout<sextant::daemon_status_t>();
  check_layout<sextant::image_t>();
  check_layout<sextant::occupancy_grid_t>();
  check_layout<sextant::octomap_t>();
  check_layout<sextant::particle_set_t>();
  check_layout<sextant::point_cloud_t>();
  check_layout<sextant::odometry2d_t>();
  check_layout<sextant::pose2d_t>();
  check_layout<sextant::pose3d_t>();
  check_layout<sextant::scan_registration_t>();
  check_layout<sextant::track_state_t>();
  check_layout<sextant::wheel_ticks_t>();
  check_layout<sextant::imu_rates_t>();
}

TEST(RuntimeWireGuard, CorruptedCountsNeverReachTheDecoder) {
  const auto scan = rt::testing::make_scan(64, 5, 1);
  const auto good = encode(scan);
  const std::size_t at = 8 + 8 + 4 + scan.frame.size() + 1 + 16;  // nranges
  int calls = 0;
  auto handler = [&](const sextant::laser_scan_t&) { ++calls; };
  rt::detail::TypedSubscription<sextant::laser_scan_t, decltype(handler)> sub(handler);
  std::string error;
  const rt::Event ev{"LASER_SCAN", 0, 0};
  ASSERT_EQ(sub.dispatch(good.data(), static_cast<int>(good.size()), ev, error),
            rt::detail::SubscriptionBase::Result::kProcessed);
  for (std::uint32_t bad :
       {0x7fffffffu, 0x40000000u, 0x20000001u, 0x10000000u, 65u, 0x80000000u, 0xffffffffu}) {
    auto p = good;
    for (int k = 0; k < 4; ++k) p[at + k] = static_cast<std::uint8_t>(bad >> (24 - 8 * k));
    EXPECT_FALSE(rt::wire_ok(rt::WireLayout<sextant::laser_scan_t>::value, p.data(),
                             static_cast<long>(p.size())));
    sextant::AllocationScope scope;  // no multi-GiB resize, no exception object
    EXPECT_EQ(sub.dispatch(p.data(), static_cast<int>(p.size()), ev, error),
              rt::detail::SubscriptionBase::Result::kDecodeError);
    EXPECT_EQ(scope.count(), 0u) << std::hex << bad;
  }
  EXPECT_EQ(calls, 1);
}

TEST(RuntimeWireGuard, RandomBitFlipsAreEitherRejectedOrDecodeCleanly) {
  Rng rng(8);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    sextant::daemon_status_t m{};
    fill(m, rng);
    auto buf = encode(m);
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f)
      buf[8 + rng() % (buf.size() - 8)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    const long n = static_cast<long>(buf.size());
    if (rt::wire_ok(rt::WireLayout<sextant::daemon_status_t>::value, buf.data(), n)) {
      // Structurally valid: the generated decoder must consume it exactly (values may differ).
      sextant::daemon_status_t d;
      ASSERT_EQ(d.decode(buf.data(), 0, static_cast<int>(n)), static_cast<int>(n));
      ++accepted;
    } else {
      ++rejected;
    }
  }
  // Both outcomes occur (flips in values keep the structure; flips in lengths break it).
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 100);
}

// A string's one NUL must be its last byte: lcm-gen's encode() writes strlen() bytes, so a NUL
// inside would make the decoded message re-encode shorter than getEncodedSize().
TEST(RuntimeWireGuard, StringsHoldingANulAreRejected) {
  sextant::pose2d_t pose{};
  pose.frame = "map";
  pose.child_frame = "base";
  const auto good = encode(pose);
  const char* layout = rt::WireLayout<sextant::pose2d_t>::value;
  ASSERT_TRUE(rt::wire_ok(layout, good.data(), static_cast<long>(good.size())));
  const std::size_t child = 8 + 8 + 4 + 4 + 4;  // fingerprint, utime, "map\0", child's length
  auto inner = good;
  inner[child + 2] = 0;  // "ba\0e\0"
  EXPECT_FALSE(rt::wire_ok(layout, inner.data(), static_cast<long>(inner.size())));
  auto unterminated = good;
  unterminated[child + 4] = '?';  // "base?" without its NUL
  EXPECT_FALSE(rt::wire_ok(layout, unterminated.data(), static_cast<long>(unterminated.size())));
}

TEST(RuntimeWireGuard, MalformedLayoutsAreRejected) {
  const auto buf = encode(rt::testing::make_scan(3, 1, 0));
  const long n = static_cast<long>(buf.size());
  for (const char* bad :
       {"i64 str f32 f32 f32 f32 i32:n f32[q] i32:m f32[m]", "i64 nosuch", "{i64", "i64:n"})
    EXPECT_EQ(rt::wire_walk(bad, buf.data(), n), -1) << bad;
  EXPECT_EQ(rt::wire_walk("i64", nullptr, 16), -1);
  EXPECT_EQ(rt::wire_walk("i64", buf.data(), 7), -1);
}
