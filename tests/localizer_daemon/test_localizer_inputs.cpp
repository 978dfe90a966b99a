// localizer daemon inputs: the map from MAP_GRID tiles (equal output to the same map from a file;
// an oversize version rejected), bad input counted and never fatal (plus INITIAL_POSE
// re-initialisation), a bad map file refused with a message naming file and field.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <limits>
#include <random>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/odometry2d_t.hpp>

#include "localizer_test_support.hpp"
#include "sextant/io/ros_map.hpp"

using namespace loctest;

namespace {
// The map cut into side x side tiles, zlib-compressed (as the mapper sends them), in shuffled
// order.
std::vector<Event> map_tiles(const sextant::map_io::GridMap& m, int side, std::int64_t map_utime,
                             std::int64_t stamp, std::uint64_t shuffle_seed) {
  std::vector<Event> out;
  const int cols = (m.width + side - 1) / side, rows = (m.height + side - 1) / side;
  for (int tr = 0; tr < rows; ++tr)
    for (int tc = 0; tc < cols; ++tc) {
      sextant::occupancy_grid_t t{};
      t.utime = stamp;
      t.map_utime = map_utime;
      t.frame = "map";
      t.resolution = static_cast<float>(m.resolution);
      t.origin_x = m.origin_x;
      t.origin_y = m.origin_y;
      t.width = m.width;
      t.height = m.height;
      t.tile_col = tc * side;
      t.tile_row = tr * side;
      t.tile_width = std::min(side, m.width - t.tile_col);
      t.tile_height = std::min(side, m.height - t.tile_row);
      t.tile_index = tr * cols + tc;
      t.tile_count = rows * cols;
      std::vector<std::uint8_t> raw;
      for (int r = 0; r < t.tile_height; ++r)
        for (int c = 0; c < t.tile_width; ++c)
          raw.push_back(static_cast<std::uint8_t>(m.at(t.tile_col + c, t.tile_row + r)));
      uLongf n = compressBound(static_cast<uLong>(raw.size()));
      t.data.resize(n);
      EXPECT_EQ(
          compress2(t.data.data(), &n, raw.data(), static_cast<uLong>(raw.size()), Z_BEST_SPEED),
          Z_OK);
      t.data.resize(n);
      t.data_size = static_cast<std::int32_t>(n);
      t.compression = sextant::occupancy_grid_t::COMPRESSION_ZLIB;
      out.push_back(encode("MAP_GRID", t, stamp));
    }
  std::mt19937_64 rng(shuffle_seed);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

std::vector<Event> channel_events(const std::vector<Event>& log, const std::string& channel) {
  std::vector<Event> out;
  for (const Event& e : log)
    if (e.channel == channel) out.push_back(e);
  return out;
}
}  // namespace

TEST(LocalizerInputs, MapFromTilesGivesTheSameOutputAsTheMapFile) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), sim_map = path("sim_map.yaml"), map = path("map.yaml");
  ASSERT_TRUE(make_sim(sim, sim_map, 15.0)) << read_file(sim + ".txt");
  sextant::map_io::GridMap m;
  ASSERT_EQ(sextant::map_io::read_ros_map(sim_map, m), "");
  // The wire carries a float resolution: the file gets the same value, so both runs see one map.
  m.resolution = static_cast<double>(static_cast<float>(m.resolution));
  sextant::map_io::RosMapWriteOptions raw;
  raw.mode = sextant::map_io::PixelMode::kRaw;
  ASSERT_EQ(sextant::map_io::write_ros_map(map, m, raw), "");

  const auto in = read_log(sim);
  const std::int64_t t0 = in.front().timestamp - 1000;
  // A stale partial version (3 of its tiles), then the full map in shuffled order with repeats.
  std::vector<Event> log;
  // 256^2 tiles, the mapper's: 6 tiles, so the map is built within the runtime's allocation
  // warm-up (20 messages per channel). Building a map allocates (likelihood field, free cells):
  // a version arriving later shows in steady_state_allocations (README, Limits).
  const auto stale = map_tiles(m, 256, 1, t0 - 10, 3);
  log.insert(log.end(), stale.begin(), stale.begin() + 3);
  const auto tiles = map_tiles(m, 256, 2, t0, 4);
  log.insert(log.end(), tiles.begin(), tiles.end());
  log.insert(log.end(), tiles.begin(),
             tiles.begin() + 2);  // re-sent tiles of the completed version
  log.insert(log.end(), in.begin(), in.end());
  const std::string tile_log = path("tiles_in.lcm");
  write_log(tile_log, log);

  const std::string common = kFilterArgs + init_args(in);
  const std::string out_file = path("file.lcm"), out_tiles = path("tiles.lcm"),
                    out_small = path("small.lcm");
  ASSERT_EQ(run(kLocalizer + " --map '" + map + "' --replay_in '" + sim + "' --replay_out '" +
                    out_file + "'" + common,
                out_file + ".txt"),
            0)
      << read_file(out_file + ".txt");
  ASSERT_EQ(
      run(kLocalizer + " --replay_in '" + tile_log + "' --replay_out '" + out_tiles + "'" + common,
          out_tiles + ".txt"),
      0)
      << read_file(out_tiles + ".txt");
  const auto a = channel_events(read_log(out_file), "POSE_ESTIMATE");
  const auto b = channel_events(read_log(out_tiles), "POSE_ESTIMATE");
  ASSERT_GT(a.size(), 100u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].data, b[i].data) << "pose " << i;
  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(read_log(out_tiles), st));
  EXPECT_EQ(detail_value(st.detail, "map_builds"), 1) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "map_versions_abandoned"), 1) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "map_tiles_rejected"), 0) << st.detail;
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;

  // A new version mid-run (the mapper re-publishing an updated map): the filter is rebuilt and,
  // being localized, re-seeded around its estimate; it keeps tracking.
  std::vector<Event> relog(log.begin(),
                           log.begin() + static_cast<std::ptrdiff_t>(log.size() - in.size()));
  const std::size_t half = in.size() / 2;
  relog.insert(relog.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(half));
  const auto v3 = map_tiles(m, 256, 3, in[half].timestamp, 5);
  relog.insert(relog.end(), v3.begin(), v3.end());
  relog.insert(relog.end(), in.begin() + static_cast<std::ptrdiff_t>(half), in.end());
  const std::string relog_in = path("relog_in.lcm"), out_re = path("relog.lcm");
  write_log(relog_in, relog);
  ASSERT_EQ(
      run(kLocalizer + " --replay_in '" + relog_in + "' --replay_out '" + out_re + "'" + common,
          out_re + ".txt"),
      0)
      << read_file(out_re + ".txt");
  const auto re = read_log(out_re);
  ASSERT_TRUE(last_status(re, st));
  EXPECT_EQ(detail_value(st.detail, "map_builds"), 2) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "localized"), 1) << st.detail;
  const TrackError re_err = track_error(in, re);
  EXPECT_EQ(re_err.matched, a.size());
  EXPECT_LT(re_err.rmse, 0.10);

  // A limit below the map's size: every version rejected and reported, no estimate, no crash.
  ASSERT_EQ(run(kLocalizer + " --replay_in '" + tile_log + "' --replay_out '" + out_small +
                    "' --map_max_cells 100000" + common,
                out_small + ".txt"),
            0)
      << read_file(out_small + ".txt");
  const auto small = read_log(out_small);
  EXPECT_TRUE(channel_events(small, "POSE_ESTIMATE").empty());
  ASSERT_TRUE(last_status(small, st));
  EXPECT_EQ(detail_value(st.detail, "map_versions_too_large"), 2) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "map_tiles_rejected"), static_cast<long>(3 + tiles.size() + 2))
      << st.detail;
  EXPECT_EQ(detail_value(st.detail, "scans_no_map"),
            static_cast<long>(channel_events(in, "LIDAR_FRONT").size()));
  EXPECT_NE(st.last_error.find("exceeds map_max_cells"), std::string::npos) << st.last_error;
}

TEST(LocalizerInputs, BadInputIsCountedAndInitialPoseReinitialises) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), map = path("map.yaml"), bad_log = path("bad_in.lcm"),
                    out = path("out.lcm");
  ASSERT_TRUE(make_sim(sim, map, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  std::vector<Event> log;
  int scans = 0, odoms = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::int64_t reinit_utime = 0;
  for (const Event& e : in) {
    log.push_back(e);
    if (e.channel == "ODOMETRY" && ++odoms == 30) {
      sextant::odometry2d_t o;
      ASSERT_TRUE(decode(e, o));
      sextant::odometry2d_t bad = o;
      bad.utime = o.utime + 1;
      bad.x = nan;
      log.push_back(encode("ODOMETRY", bad, e.timestamp));  // NaN
      bad = o;
      bad.utime = o.utime - 100'000;
      log.push_back(encode("ODOMETRY", bad, e.timestamp));  // time going backwards
      Event cut = e;
      cut.data.resize(cut.data.size() / 2);
      log.push_back(cut);  // truncated payload: decode error
    }
    if (e.channel == "LIDAR_FRONT") {
      ++scans;
      sextant::laser_scan_t s;
      ASSERT_TRUE(decode(e, s));
      if (scans == 5) {  // oversize (inside the decode warm-up: the runtime grows its buffer once)
        sextant::laser_scan_t big = s;
        big.utime += 1000;
        big.nranges = 1200;
        big.angle_increment =
            s.angle_increment * static_cast<float>(s.nranges) / 1200.0f;  // same field of view
        big.ranges.assign(1200, 3.0f);
        log.push_back(encode("LIDAR_FRONT", big, e.timestamp));
      }
      if (scans >= 40 && scans < 43) {
        // No valid beam. Replaces the real scan: a filter update needs update_min_d of motion
        // first (a scan without motion is skipped before its beams are looked at), so three in a
        // row make at least one reach the beam check.
        log.pop_back();
        sextant::laser_scan_t bad = s;
        for (float& r : bad.ranges) r = static_cast<float>(nan);
        log.push_back(encode("LIDAR_FRONT", bad, e.timestamp));
      }
      if (scans == 44) {
        sextant::laser_scan_t bad = s;
        bad.utime -= 500'000;
        log.push_back(encode("LIDAR_FRONT", bad, e.timestamp));  // time going backwards
      }
    }
    sextant::pose2d_t truth;
    if (e.channel == "GROUND_TRUTH" && scans == 20 && reinit_utime == 0 && decode(e, truth)) {
      sextant::pose2d_t p = truth;
      p.frame = "odom";
      log.push_back(encode("INITIAL_POSE", p, e.timestamp));  // wrong frame
      p.frame = "map";
      p.theta = nan;
      log.push_back(encode("INITIAL_POSE", p, e.timestamp));  // NaN
      p = truth;
      p.frame = "map";
      p.cov[0] = p.cov[4] = 0.05 * 0.05;
      p.cov[8] = 0.03 * 0.03;
      log.push_back(encode("INITIAL_POSE", p, e.timestamp));  // good: re-initialise at the truth
      reinit_utime = truth.utime;
    }
  }
  write_log(bad_log, log);
  // Started 2 m off the truth; the INITIAL_POSE at 2 s puts it on the truth. Without that
  // message (the control run) the filter stays lost.
  sextant::pose2d_t t0;
  for (const Event& e : in)
    if (e.channel == "GROUND_TRUTH" && decode(e, t0)) break;
  const std::string wrong_start = " --init pose --init_x " + std::to_string(t0.x + 2.0) +
                                  " --init_y " + std::to_string(t0.y) +
                                  " --init_sigma_xy 0.1 --init_sigma_theta 0.05";
  const std::string args = " --map '" + map + "'" + wrong_start + kFilterArgs;
  ASSERT_EQ(run(kLocalizer + args + " --replay_in '" + bad_log + "' --replay_out '" + out + "'",
                out + ".txt"),
            0)
      << read_file(out + ".txt");
  std::vector<Event> control_log;
  for (const Event& e : log)
    if (e.channel != "INITIAL_POSE") control_log.push_back(e);
  const std::string control_in = path("control_in.lcm"), control_out = path("control_out.lcm");
  write_log(control_in, control_log);
  ASSERT_EQ(run(kLocalizer + args + " --replay_in '" + control_in + "' --replay_out '" +
                    control_out + "'",
                control_out + ".txt"),
            0);
  const TrackError lost = track_error(in, read_log(control_out), reinit_utime + 1);
  EXPECT_GT(lost.rmse, 0.5) << "the control run should be lost without INITIAL_POSE";
  const auto o = read_log(out);
  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(o, st));
  const std::string& d = st.detail;
  EXPECT_EQ(detail_value(d, "odometry_nonfinite"), 1) << d;
  EXPECT_EQ(detail_value(d, "odometry_backwards"), 1) << d;
  EXPECT_EQ(detail_value(d, "scans_rejected"), 2) << d;  // oversize + backwards
  const long no_beams = detail_value(d, "scans_no_beams");
  EXPECT_GE(no_beams, 1) << d;
  EXPECT_LE(no_beams, 3) << d;
  EXPECT_EQ(detail_value(d, "initial_poses"), 1) << d;
  EXPECT_EQ(detail_value(d, "initial_poses_bad"), 2) << d;
  EXPECT_EQ(detail_value(d, "drops"), 6 + no_beams) << d;
  for (const auto& c : st.channels) {
    if (c.channel == "ODOMETRY") {
      EXPECT_EQ(c.dropped, 3);
      EXPECT_EQ(c.decode_errors, 1);
    }
    if (c.channel == "LIDAR_FRONT") {
      EXPECT_EQ(c.dropped, 2 + no_beams);
      EXPECT_EQ(c.decode_errors, 0);
    }
    if (c.channel == "INITIAL_POSE") {
      EXPECT_EQ(c.dropped, 2);
    }
  }
  EXPECT_EQ(st.steady_state_allocations, 0) << d;
  EXPECT_EQ(detail_value(d, "localized"), 1) << d;
  const TrackError err = track_error(in, o, reinit_utime + 1);
  EXPECT_GT(err.matched, 150u);
  EXPECT_LT(err.rmse, 0.10) << "after INITIAL_POSE";
}

TEST(LocalizerInputs, BadMapFileIsAConfigurationErrorNamingFileAndField) {
  if (!std::filesystem::exists(kLocalizer)) GTEST_SKIP() << "missing " << kLocalizer;
  const std::string yaml = path("map.yaml"), pgm = path("map.pgm"), log = path("stderr.txt");
  std::ofstream(pgm, std::ios::binary) << "P5\n100 50\n255\n"
                                       << std::string(4000, '\xfe');  // 5000 bytes promised
  std::ofstream(yaml) << "image: " << std::filesystem::path(pgm).filename().string()
                      << "\nresolution: 0.05\norigin: [0, 0, 0]\n";
  EXPECT_EQ(run(kLocalizer + " --map '" + yaml + "'", log), 2);
  std::string err = read_file(log);
  EXPECT_NE(err.find("map.pgm"), std::string::npos) << err;
  EXPECT_NE(err.find("100x50"), std::string::npos) << err;
  std::ofstream(yaml) << "image: " << std::filesystem::path(pgm).filename().string()
                      << "\norigin: [0, 0, 0]\n";
  EXPECT_EQ(run(kLocalizer + " --map '" + yaml + "'", log), 2);
  err = read_file(log);
  EXPECT_NE(err.find("map.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("'resolution'"), std::string::npos) << err;
  // Finite but absurd resolution / origin (a corrupt file, not a map).
  const std::pair<const char*, const char*> absurd[] = {
      {"resolution: 5e-324\norigin: [0, 0, 0]\n", "'resolution'"},
      {"resolution: 0.05\norigin: [1e308, 0, 0]\n", "'origin'"}};
  for (const auto& [bad, field] : absurd) {
    std::ofstream(yaml) << "image: " << std::filesystem::path(pgm).filename().string() << "\n"
                        << bad;
    EXPECT_EQ(run(kLocalizer + " --map '" + yaml + "'", log), 2) << bad;
    err = read_file(log);
    EXPECT_NE(err.find("map.yaml:"), std::string::npos) << err;
    EXPECT_NE(err.find(field), std::string::npos) << err;
  }
  EXPECT_EQ(run(kLocalizer + " --map '" + path("absent.yaml") + "'", log), 2);
  EXPECT_NE(read_file(log).find("absent.yaml"), std::string::npos);
}
