// The live daemon on memq://: decode into preallocated messages without allocating, garbled /
// truncated / wrong-fingerprint payloads counted and survived, status contents, signals.
#include <gtest/gtest.h>
#include <lcm/lcm.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <sextant/allocation_counter/allocation_counter.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <sextant/runtime/latency_window.hpp>
#include <thread>

#include "echo_daemon.hpp"
#include "runtime_test_support.hpp"

namespace rt = sextant::runtime;
using rt::testing::EchoDaemon;
using rt::testing::encode;
using rt::testing::make_scan;

namespace {

std::vector<std::string> live_args(std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"echo", "--lcm_url=memq://", "--alloc_warmup=1",
                                "--status_period=3600"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::optional<int> configure(EchoDaemon& e, const std::vector<std::string>& args) {
  std::vector<const char*> argv;
  for (const auto& s : args) argv.push_back(s.c_str());
  return e.configure(static_cast<int>(argv.size()), argv.data());
}

// Collects every message of one channel on the daemon's memq instance, decoded as Msg.
template <class Msg>
struct Collector {
  std::vector<Msg> messages;
  int decode_failures = 0;
  static void on_message(const lcm_recv_buf_t* rbuf, const char*, void* user) {
    auto* self = static_cast<Collector*>(user);
    Msg m;
    if (m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) !=
        static_cast<int>(rbuf->data_size))
      ++self->decode_failures;
    else
      self->messages.push_back(std::move(m));
  }
  void attach(lcm_t* lcm, const std::string& channel) {
    lcm_subscribe(lcm, channel.c_str(), &Collector::on_message, this);
  }
};

// Handles everything queued on memq (each publish can queue an output, which needs its own
// handle() to reach the collectors).
void drain(rt::Daemon& d) {
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(d.poll(0));
}

// Offset of nranges in an encoded laser_scan_t: fingerprint, utime, frame (len + bytes + NUL),
// four floats (generated-code layout of lcmtypes/laser_scan_t.lcm).
const rt::ChannelCounters& counters(const rt::Daemon& d, const std::string& channel) {
  for (const auto& c : d.channels())
    if (c.channel == channel) return c;
  ADD_FAILURE() << "no channel " << channel;
  static const rt::ChannelCounters none;
  return none;
}

std::size_t nranges_offset(const sextant::laser_scan_t& s) {
  return 8 + 8 + 4 + s.frame.size() + 1 + 16;
}

void put_be32(std::vector<std::uint8_t>& buf, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int k = 0; k < 4; ++k) buf[at + k] = static_cast<std::uint8_t>(u >> (24 - 8 * k));
}

}  // namespace

TEST(RuntimeDecode, ReusedMessageDecodesWithoutAllocating) {
  std::vector<sextant::laser_scan_t> scans;
  for (int i = 0; i < 8; ++i) scans.push_back(make_scan(100 + 97 * i, 7 + i, i, i % 2 == 0));
  std::vector<std::vector<std::uint8_t>> payloads;
  for (const auto& s : scans) payloads.push_back(encode(s));
  // Oracle: the sum of ranges of each scan, computed from the source messages.
  std::vector<double> expected;
  for (const auto& s : scans)
    expected.push_back(std::accumulate(s.ranges.begin(), s.ranges.end(), 0.0));

  double sum = 0.0;
  std::int32_t intensities = 0;
  auto handler = [&](const sextant::laser_scan_t& m) {
    sum = std::accumulate(m.ranges.begin(), m.ranges.end(), 0.0);
    intensities = m.nintensities;
  };
  rt::detail::TypedSubscription<sextant::laser_scan_t, decltype(handler)> sub(handler);
  std::string error;
  const rt::Event ev{"LASER_SCAN", 0, 0};
  // Warm-up: one pass over all payloads sizes every reused vector (ranges and intensities
  // reach their largest size in different scans).
  for (const auto& p : payloads)
    ASSERT_EQ(sub.dispatch(p.data(), static_cast<int>(p.size()), ev, error),
              rt::detail::SubscriptionBase::Result::kProcessed);

  sextant::AllocationScope scope;
  for (int round = 0; round < 200; ++round) {
    const std::size_t k = static_cast<std::size_t>(round) % payloads.size();
    const auto r =
        sub.dispatch(payloads[k].data(), static_cast<int>(payloads[k].size()), ev, error);
    ASSERT_EQ(r, rt::detail::SubscriptionBase::Result::kProcessed);
    ASSERT_EQ(sum, expected[k]);  // same float values summed in the same order: exact
    ASSERT_EQ(intensities, scans[k].nintensities);
  }
  EXPECT_EQ(scope.count(), 0u) << "decode into the reused message allocated";
}

// point_cloud_t's points are a nested array (a vector of 3-float vectors): clouds of varying
// size must decode without allocating too, once the largest has been seen (DecodePool).
TEST(RuntimeDecode, VaryingPointCloudsDecodeWithoutAllocating) {
  std::vector<std::vector<std::uint8_t>> payloads;
  std::vector<double> expected;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coord(-20.0f, 20.0f);
  for (int n : {400, 37, 250, 0, 399, 1, 120}) {
    sextant::point_cloud_t c{};
    c.utime = n;
    c.frame = n % 2 ? "lidar" : "velodyne";
    c.npoints = n;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      c.points.push_back({coord(rng), coord(rng), coord(rng)});
      for (float v : c.points.back()) sum += v;
    }
    c.nintensities = 0;
    payloads.push_back(encode(c));
    expected.push_back(sum);
  }
  double sum = 0.0;
  std::size_t seen = 0;
  auto handler = [&](const sextant::point_cloud_t& m) {
    sum = 0.0;
    for (const auto& p : m.points)
      for (float v : p) sum += v;
    seen = m.points.size();
  };
  rt::detail::TypedSubscription<sextant::point_cloud_t, decltype(handler)> sub(handler);
  std::string error;
  const rt::Event ev{"CLOUD", 0, 0};
  for (const auto& p : payloads)  // warm-up: the largest cloud sizes the pool
    ASSERT_EQ(sub.dispatch(p.data(), static_cast<int>(p.size()), ev, error),
              rt::detail::SubscriptionBase::Result::kProcessed);
  sextant::AllocationScope scope;
  for (int round = 0; round < 100; ++round) {
    const std::size_t k = static_cast<std::size_t>(round * 3) % payloads.size();
    ASSERT_EQ(sub.dispatch(payloads[k].data(), static_cast<int>(payloads[k].size()), ev, error),
              rt::detail::SubscriptionBase::Result::kProcessed);
    ASSERT_EQ(sum, expected[k]);  // same floats, same order: exact
    ASSERT_EQ(static_cast<std::int32_t>(seen), sub.message().npoints);
  }
  EXPECT_EQ(scope.count(), 0u) << "decoding clouds of varying size allocated";
  // A truncated payload is still rejected after the pool adjusted the message.
  const auto& big = payloads[0];
  EXPECT_EQ(sub.dispatch(big.data(), static_cast<int>(big.size()) - 5, ev, error),
            rt::detail::SubscriptionBase::Result::kDecodeError);
}

// LCM 1.3's decode() skips the resize of an array whose count is 0; the runtime must still
// hand the handler a message whose arrays match their counts.
TEST(RuntimeDecode, EmptyArraysAfterFullOnesReachTheHandlerEmpty) {
  const sextant::laser_scan_t full = make_scan(50, 3, 1, true);
  sextant::laser_scan_t empty = full;  // same frame and limits, no beams
  empty.nranges = 0;
  empty.ranges.clear();
  empty.nintensities = 0;
  empty.intensities.clear();
  sextant::point_cloud_t cloud{};
  cloud.frame = "velodyne";
  cloud.npoints = 4;
  cloud.points.assign(4, std::vector<float>{1.0f, 2.0f, 3.0f});
  sextant::point_cloud_t no_points = cloud;
  no_points.npoints = 0;
  no_points.points.clear();

  std::vector<std::size_t> ranges_seen, intensities_seen, points_seen;
  auto on_scan = [&](const sextant::laser_scan_t& m) {
    ranges_seen.push_back(m.ranges.size());
    intensities_seen.push_back(m.intensities.size());
  };
  auto on_cloud = [&](const sextant::point_cloud_t& m) { points_seen.push_back(m.points.size()); };
  rt::detail::TypedSubscription<sextant::laser_scan_t, decltype(on_scan)> scans(on_scan);
  rt::detail::TypedSubscription<sextant::point_cloud_t, decltype(on_cloud)> clouds(on_cloud);
  std::string error;
  const rt::Event ev{"X", 0, 0};
  using R = rt::detail::SubscriptionBase::Result;
  for (const sextant::laser_scan_t* m :
       std::array<const sextant::laser_scan_t*, 4>{&full, &empty, &full, &empty}) {
    const auto p = encode(*m);
    ASSERT_EQ(scans.dispatch(p.data(), static_cast<int>(p.size()), ev, error), R::kProcessed);
  }
  for (const sextant::point_cloud_t* m :
       std::array<const sextant::point_cloud_t*, 2>{&cloud, &no_points}) {
    const auto p = encode(*m);
    ASSERT_EQ(clouds.dispatch(p.data(), static_cast<int>(p.size()), ev, error), R::kProcessed);
  }
  EXPECT_EQ(ranges_seen, (std::vector<std::size_t>{50, 0, 50, 0}));
  EXPECT_EQ(intensities_seen, (std::vector<std::size_t>{50, 0, 50, 0}));
  EXPECT_EQ(points_seen, (std::vector<std::size_t>{4, 0}));
}

TEST(RuntimeDecode, StrictDecodeRejectsTruncatedTrailingAndForeignPayloads) {
  int calls = 0;
  auto handler = [&](const sextant::laser_scan_t&) { ++calls; };
  rt::detail::TypedSubscription<sextant::laser_scan_t, decltype(handler)> sub(handler);
  std::string error;
  const rt::Event ev{"LASER_SCAN", 0, 0};
  const auto good = encode(make_scan(50, 1, 0));
  using R = rt::detail::SubscriptionBase::Result;
  for (std::size_t n = 0; n < good.size(); ++n)  // every proper prefix
    ASSERT_EQ(sub.dispatch(good.data(), static_cast<int>(n), ev, error), R::kDecodeError) << n;
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(sub.dispatch(longer.data(), static_cast<int>(longer.size()), ev, error),
            R::kDecodeError);
  sextant::pose2d_t pose;
  pose.frame = "map";
  const auto foreign = encode(pose);
  EXPECT_EQ(sub.dispatch(foreign.data(), static_cast<int>(foreign.size()), ev, error),
            R::kDecodeError);
  auto negative = good;
  put_be32(negative, nranges_offset(make_scan(50, 1, 0)), -5);
  EXPECT_EQ(sub.dispatch(negative.data(), static_cast<int>(negative.size()), ev, error),
            R::kDecodeError);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(sub.dispatch(good.data(), static_cast<int>(good.size()), ev, error), R::kProcessed);
  EXPECT_EQ(calls, 1);
}

TEST(RuntimeDaemon, MalformedPayloadsOnMemqAreCountedAndSurvived) {
  EchoDaemon echo;
  ASSERT_EQ(configure(echo, live_args({"--throw_on_empty"})), std::nullopt);
  rt::Daemon& d = echo.daemon();
  lcm_t* lcm = d.lcm();
  ASSERT_NE(lcm, nullptr);
  Collector<sextant::laser_scan_t> out;
  out.attach(lcm, echo.config().scan_out);

  std::mt19937_64 rng(2024);
  std::vector<sextant::laser_scan_t> sent_valid;
  int sent = 0, bad_decode = 0, nan_drops = 0, throws = 0;
  auto publish = [&](const std::vector<std::uint8_t>& p) {
    lcm_publish(lcm, "LASER_SCAN", p.data(), static_cast<unsigned>(p.size()));
    ++sent;
    drain(d);
  };
  for (int i = 0; i < 400; ++i) {
    auto scan = make_scan(10 + static_cast<int>(rng() % 700), rng(), i);
    auto payload = encode(scan);
    switch (rng() % 8) {
      case 0:  // truncated at a random point
        payload.resize(rng() % payload.size());
        ++bad_decode;
        break;
      case 1:  // random garbage, random length (a wrong fingerprint with near certainty)
        payload.resize(rng() % 300);
        for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
        ++bad_decode;
        break;
      case 2: {  // another type on this channel: fingerprint mismatch
        sextant::pose2d_t pose;
        pose.x = 1.0;
        payload = encode(pose);
        ++bad_decode;
        break;
      }
      case 3:  // one garbled byte appended
        payload.push_back(0xAB);
        ++bad_decode;
        break;
      case 4: {  // a corrupted array count behind a correct fingerprint
        const std::int32_t counts[] = {-1 - static_cast<std::int32_t>(rng() % 1000), 0x7fffffff,
                                       0x40000000, 0x20000001, scan.nranges + 1};
        put_be32(payload, nranges_offset(scan), counts[rng() % 5]);
        ++bad_decode;
        break;
      }
      case 5:  // decodes, but its content is invalid: a content drop
        scan.ranges[rng() % scan.ranges.size()] = std::numeric_limits<float>::quiet_NaN();
        payload = encode(scan);
        ++nan_drops;
        break;
      case 6:  // an empty scan makes this handler throw: a drop, never fatal
        scan.nranges = 0;
        scan.ranges.clear();
        payload = encode(scan);
        ++throws;
        break;
      default:
        sent_valid.push_back(scan);
        break;
    }
    publish(payload);
  }

  const auto& in = counters(d, "LASER_SCAN");
  ASSERT_TRUE(in.subscribed);
  EXPECT_EQ(in.messages, sent);
  EXPECT_EQ(in.decode_errors, bad_decode);
  EXPECT_EQ(in.dropped, bad_decode + nan_drops + throws);
  EXPECT_EQ(d.processed(), static_cast<std::int64_t>(sent_valid.size()));
  EXPECT_EQ(echo.echoed(), static_cast<std::int64_t>(sent_valid.size()));

  // Every valid scan came out, in order, with ranges scaled (an independent check of the
  // decode -> handler -> encode -> publish path).
  ASSERT_EQ(out.decode_failures, 0);
  ASSERT_EQ(out.messages.size(), sent_valid.size());
  const float k = static_cast<float>(echo.config().scale);
  for (std::size_t i = 0; i < sent_valid.size(); ++i) {
    ASSERT_EQ(out.messages[i].utime, sent_valid[i].utime);
    ASSERT_EQ(out.messages[i].nranges, sent_valid[i].nranges);
    for (std::size_t j = 0; j < sent_valid[i].ranges.size(); ++j)
      ASSERT_EQ(out.messages[i].ranges[j], sent_valid[i].ranges[j] * k);
  }
  const auto& st = d.status();
  EXPECT_NE(st.last_error.find("LASER_SCAN"), std::string::npos) << st.last_error;
  // Still alive and processing after all that.
  const auto last = make_scan(20, 99, 1000);
  publish(encode(last));
  EXPECT_EQ(echo.echoed(), static_cast<std::int64_t>(sent_valid.size()) + 1);
}

TEST(RuntimeDaemon, SteadyStateHandlersAllocateNothingAndStatusMatches) {
  EchoDaemon echo;
  ASSERT_EQ(configure(echo, live_args()), std::nullopt);
  rt::Daemon& d = echo.daemon();
  lcm_t* lcm = d.lcm();
  Collector<sextant::daemon_status_t> status;
  status.attach(lcm, "SEXTANT_STATUS");

  // First (warm-up) message is the largest, so every later one fits the reused buffers.
  const int n = 300;
  std::int64_t bytes = 0;
  for (int i = 0; i < n; ++i) {
    const auto payload = encode(make_scan(i == 0 ? 1081 : 50 + (i * 37) % 1000, i, i, true));
    bytes += static_cast<std::int64_t>(payload.size());
    lcm_publish(lcm, "LASER_SCAN", payload.data(), static_cast<unsigned>(payload.size()));
    drain(d);
  }
  EXPECT_EQ(d.steady_state_allocations(), 0);
  EXPECT_EQ(d.processed(), n);

  d.publish_status();
  drain(d);
  ASSERT_EQ(status.messages.size(), 1u);
  const sextant::daemon_status_t& s = status.messages.back();
  EXPECT_EQ(s.name, "echo");
  EXPECT_EQ(s.pid, static_cast<std::int32_t>(getpid()));
  EXPECT_EQ(s.state, sextant::daemon_status_t::STATE_RUNNING);
  EXPECT_EQ(s.processed, n);
  EXPECT_EQ(s.steady_state_allocations, 0);
  ASSERT_EQ(s.nchannels, 4);  // 1 input, then outputs: status, scans, checkpoints
  EXPECT_EQ(s.channels[0].channel, "LASER_SCAN");
  EXPECT_TRUE(s.channels[0].subscribed);
  EXPECT_EQ(s.channels[0].messages, n);
  EXPECT_EQ(s.channels[0].bytes, bytes);
  EXPECT_EQ(s.channels[0].dropped, 0);
  EXPECT_EQ(s.channels[1].channel, "SEXTANT_STATUS");
  EXPECT_EQ(s.channels[2].channel, "LASER_SCAN_ECHO");
  EXPECT_FALSE(s.channels[2].subscribed);
  EXPECT_EQ(s.channels[2].messages, n);
  EXPECT_EQ(s.channels[2].bytes, bytes);  // same sizes: only values were scaled
  EXPECT_EQ(s.detail, "echoed=300");
  EXPECT_GE(s.latency_p50, 0.0);
  EXPECT_LE(s.latency_p50, s.latency_p99);
  EXPECT_LE(s.latency_p99, s.latency_max);
  EXPECT_GT(s.latency_max, 0.0);
}

namespace {
// A helper thread a handler hands work to and waits for, as the grid and octree cores do with
// their insertion workers. Each job makes `allocations` heap allocations on the helper thread.
class Helper {
 public:
  Helper() : thread_([this] { loop(); }) {}
  ~Helper() {
    {
      std::lock_guard<std::mutex> l(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void run(int allocations) {
    std::unique_lock<std::mutex> l(m_);
    job_ = allocations;
    cv_.notify_all();
    cv_.wait(l, [this] { return job_ < 0; });
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> l(m_);
    while (true) {
      cv_.wait(l, [this] { return quit_ || job_ >= 0; });
      if (quit_) return;
      for (int i = 0; i < job_; ++i) {
        // ::operator new itself (not a new-expression, which the compiler may elide).
        void* p = ::operator new(64);
        sink_ = p;
        ::operator delete(p);
      }
      job_ = -1;
      cv_.notify_all();
    }
  }
  std::mutex m_;
  std::condition_variable cv_;
  int job_ = -1;
  bool quit_ = false;
  void* volatile sink_ = nullptr;
  std::thread thread_;  // last: started once the members above exist
};
}  // namespace

// Positive control of the allocation accounting: allocations a helper thread makes while the
// handler waits for it are steady-state allocations of the daemon (and shown as other threads'
// in the status detail); the same handler with a job that allocates nothing counts 0.
TEST(RuntimeDaemon, AllocationsOfHelperThreadsCountAsTheHandlers) {
  for (const int per_message : {0, 3}) {
    sextant::io::ParamTable params;
    rt::Daemon d("helper", params);
    std::vector<const char*> argv = {"helper", "--lcm_url=memq://", "--alloc_warmup=2",
                                     "--status_period=3600"};
    ASSERT_EQ(d.configure(static_cast<int>(argv.size()), argv.data()), std::nullopt);
    Helper helper;
    std::int64_t handled = 0;
    d.subscribe<sextant::pose2d_t>("POSE", [&](const sextant::pose2d_t&) {
      helper.run(per_message);
      ++handled;
    });
    sextant::pose2d_t p{};
    p.frame = "map";
    p.child_frame = "base";
    const int n = 50;
    for (int i = 0; i < n; ++i) {
      p.utime = 1000 + i * 1000;
      const auto bytes = encode(p);
      lcm_publish(d.lcm(), "POSE", bytes.data(), static_cast<unsigned>(bytes.size()));
      ASSERT_TRUE(d.poll(0));
    }
    ASSERT_EQ(handled, n);
    // The first alloc_warmup messages are warm-up; every later one made per_message.
    EXPECT_EQ(d.steady_state_allocations(), static_cast<std::int64_t>(per_message) * (n - 2));
    EXPECT_EQ(d.other_thread_allocations(), static_cast<std::int64_t>(per_message) * (n - 2));
    const std::string detail = d.status().detail;
    if (per_message > 0)
      EXPECT_NE(detail.find("alloc_other_threads=" + std::to_string(per_message * (n - 2))),
                std::string::npos)
          << detail;
    else
      EXPECT_EQ(detail.find("alloc_other_threads"), std::string::npos) << detail;
  }
}

TEST(RuntimeDaemon, StatusTimerPublishesOnTheTimeoutPath) {
  EchoDaemon echo;
  ASSERT_EQ(configure(echo, {"echo", "--lcm_url=memq://", "--status_period=0.02"}), std::nullopt);
  rt::Daemon& d = echo.daemon();
  Collector<sextant::daemon_status_t> status;
  status.attach(d.lcm(), "SEXTANT_STATUS");
  // No traffic at all: only the timer can produce these. Bounded by a generous deadline.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (status.messages.size() < 3 && std::chrono::steady_clock::now() < deadline)
    ASSERT_TRUE(d.poll(50));
  ASSERT_GE(status.messages.size(), 3u);
  // Each report counts the previous ones on the status channel.
  for (std::size_t i = 0; i < status.messages.size(); ++i)
    EXPECT_EQ(status.messages[i].channels[1].messages, static_cast<std::int64_t>(i));
  EXPECT_LE(status.messages[0].uptime, status.messages.back().uptime);
}

TEST(RuntimeDaemon, LatencyWindowMatchesSortedOracle) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 5000.0);
  rt::LatencyWindow w(64);
  std::vector<double> all;
  for (int i = 0; i < 500; ++i) {
    const double v = u(rng);
    w.add(v);
    all.push_back(v);
    std::vector<double> window(
        all.end() - std::min<std::ptrdiff_t>(64, static_cast<std::ptrdiff_t>(all.size())),
        all.end());
    std::sort(window.begin(), window.end());
    auto rank = [&](double p) {
      const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(window.size())));
      return window[std::max<std::size_t>(k, 1) - 1];
    };
    sextant::AllocationScope scope;
    const auto s = w.summary();
    ASSERT_EQ(scope.count(), 0u);
    ASSERT_EQ(s.p50, rank(0.5));
    ASSERT_EQ(s.p99, rank(0.99));
    ASSERT_EQ(s.max, *std::max_element(all.begin(), all.end()));
  }
  w.add(-3.0);  // a clock step backwards is clamped
  EXPECT_EQ(w.size(), 64u);
}

TEST(RuntimeDaemon, SigtermAndSigintStopRunWithExitZeroAfterShutdownHooks) {
  for (int signo : {SIGTERM, SIGINT}) {
    const std::string marker = rt::testing::output_path("marker_" + std::to_string(signo));
    std::filesystem::remove(marker);
    EchoDaemon echo;
    ASSERT_EQ(configure(echo, live_args({"--shutdown_marker=" + marker})), std::nullopt);
    rt::Daemon& d = echo.daemon();
    std::atomic<bool> looping{false};
    // Signal only once the loop runs (a timer fires only inside run()): tests its wake-up.
    d.every(0.01, [&](std::int64_t) { looping = true; });
    int hooks = 0;
    d.on_shutdown([&] { ++hooks; });
    std::thread killer([&] {
      while (!looping) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      kill(getpid(), signo);
    });
    const int rc = d.run();
    killer.join();
    EXPECT_EQ(rc, 0) << signo;
    EXPECT_EQ(hooks, 1);
    EXPECT_TRUE(std::filesystem::exists(marker)) << "the echo daemon's own hook ran";
    EXPECT_EQ(d.status().state, sextant::daemon_status_t::STATE_STOPPING);
    EXPECT_EQ(counters(d, "SEXTANT_STATUS").messages, 1) << "the final status went out";
  }
}

TEST(RuntimeDaemon, RequestStopFromAnotherThread) {
  EchoDaemon echo;
  ASSERT_EQ(configure(echo, live_args()), std::nullopt);
  rt::Daemon& d = echo.daemon();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    d.request_stop();
  });
  EXPECT_EQ(d.run(), 0);
  stopper.join();
  EXPECT_FALSE(d.poll(0));
}

TEST(RuntimeDaemon, SignalBetweenConfigureAndRunIsAnOrderlyStop) {
  EchoDaemon echo;
  ASSERT_EQ(configure(echo, live_args()), std::nullopt);
  rt::Daemon& d = echo.daemon();
  int hooks = 0;
  d.on_shutdown([&] { ++hooks; });
  ASSERT_EQ(raise(SIGTERM), 0);  // handled (configure() installed the handler): not fatal
  EXPECT_EQ(d.run(), 0);
  EXPECT_EQ(hooks, 1);
  EXPECT_EQ(counters(d, "SEXTANT_STATUS").messages, 1);  // the final status
}

// A daemon's table holds the runtime's own parameters beside the caller's, and --help lists
// every entry with its flag, config key, doc and default.
TEST(RuntimeDaemon, HelpListsEveryParameterIncludingBuiltIns) {
  double ratio = 0.5;
  std::string channel = "LASER_SCAN";
  sextant::io::ParamTable t;
  t.add("ratio", "a ratio", &ratio, 0.0, 1.0);
  t.add_channel("channel", "input channel", &channel);
  rt::Daemon daemon("helpdaemon", t);
  const std::string help = t.help();
  ASSERT_GE(t.entries().size(), 10u);
  for (const sextant::io::ParamEntry& e : t.entries()) {
    EXPECT_NE(help.find(sextant::io::flag_name(e.name) + "=<"), std::string::npos) << e.name;
    EXPECT_NE(help.find("(config file: " + e.name + ")"), std::string::npos) << e.name;
    EXPECT_NE(help.find(e.doc), std::string::npos) << e.name;
    EXPECT_NE(help.find("default: " + e.default_text), std::string::npos) << e.name;
  }
  for (const char* builtin : {"lcm_url", "status_channel", "status_period", "replay_in",
                              "replay_out", "replay_passthrough", "alloc_warmup", "queue_capacity"})
    EXPECT_NE(t.find(builtin), nullptr) << builtin;
  EXPECT_NE(help.find("range [0, 1]"), std::string::npos);
  EXPECT_NE(help.find("range [0.01, 3600]"), std::string::npos);  // status_period
}
