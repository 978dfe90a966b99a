// Writes the seed inputs of every fuzz target into <dir>/<target>/ with the project's own
// encoders and writers (lcm-gen encode(), liblcm's LogFile, write_ros_map, write_color_model,
// OcTree::write/writeBinary, cv::imencode), plus a few hand-written text files in the
// documented formats. tools/fuzz/run merges them into tests/fuzz/corpus (-merge=1 keeps only
// the inputs that add coverage).
//   fuzz_make_seeds OUT_DIR [CARMEN_LOG]   (CARMEN_LOG: its first lines become seeds)
#include <octomap/OcTree.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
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
#include <sstream>
#include <string>
#include <vector>

#include "sextant/io/color_model_file.hpp"
#include "sextant/io/ros_map.hpp"

namespace fs = std::filesystem;

namespace {

fs::path g_out;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

template <class Msg>
std::string encode(const Msg& m) {
  std::string out(static_cast<std::size_t>(m.getEncodedSize()), '\0');
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

// lcm_messages input: [selector][len(p1), 2 bytes][p1][p2] (lcm_messages_fuzz.cpp).
template <class Msg>
void message_seeds(int selector, const Msg& full) {
  const Msg empty{};
  const std::string a = encode(full), b = encode(empty);
  auto seed = [&](const std::string& p1, const std::string& p2, const char* tag) {
    std::string s;
    s += static_cast<char>(selector);
    s += static_cast<char>((p1.size() >> 8) & 0xff);
    s += static_cast<char>(p1.size() & 0xff);
    put("lcm_messages", std::string(Msg::getTypeName()) + tag, s + p1 + p2);
  };
  seed(a, b, "_full_then_empty");
  seed(b, a, "_empty_then_full");
}

void lcm_message_seeds() {
  int i = 0;
  sextant::ball_detection_t det{};
  det.u = 120;
  message_seeds(i++, det);
  sextant::ball_detections_t dets{};
  dets.frame = "camera";
  dets.ndetections = 2;
  dets.detections = {det, det};
  message_seeds(i++, dets);
  sextant::channel_stats_t cs{};
  cs.channel = "LIDAR_FRONT";
  cs.messages = 10;
  message_seeds(i++, cs);
  sextant::daemon_status_t st{};
  st.name = "mapper";
  st.nchannels = 2;
  st.channels = {cs, cs};
  st.last_error = "none";
  message_seeds(i++, st);
  sextant::image_t img{};
  img.frame = "camera";
  img.width = 2;
  img.height = 2;
  img.row_stride = 6;
  img.size = 12;
  img.data.assign(12, 7);
  message_seeds(i++, img);
  sextant::imu_rates_t imu{};
  imu.frame = "imu";
  imu.has_accel = 1;
  message_seeds(i++, imu);
  sextant::laser_scan_t scan{};
  scan.utime = 1000000;
  scan.frame = "laser";
  scan.angle_min = -1.57f;
  scan.angle_increment = 0.01f;
  scan.range_max = 30;
  scan.nranges = 5;
  scan.ranges = {1, 2, 3, 4, 5};
  scan.nintensities = 5;
  scan.intensities = {9, 9, 9, 9, 9};
  message_seeds(i++, scan);
  sextant::occupancy_grid_t grid{};
  grid.frame = "map";
  grid.resolution = 0.05f;
  grid.width = grid.tile_width = 4;
  grid.height = grid.tile_height = 4;
  grid.tile_count = 1;
  grid.data_size = 16;
  grid.data.assign(16, 0);
  message_seeds(i++, grid);
  sextant::octomap_t om{};
  om.frame = "map";
  om.resolution = 0.1;
  om.binary = 1;
  om.size = 6;
  om.data = {1, 2, 3, 4, 5, 6};
  message_seeds(i++, om);
  sextant::odometry2d_t odo{};
  odo.frame = "odom";
  odo.child_frame = "base";
  odo.x = 1;
  message_seeds(i++, odo);
  sextant::particle_set_t ps{};
  ps.frame = "map";
  ps.total_particles = 3;
  ps.nparticles = 3;
  ps.x = ps.y = ps.theta = {1, 2, 3};
  ps.weight = {0.2f, 0.3f, 0.5f};
  message_seeds(i++, ps);
  sextant::point_cloud_t pc{};
  pc.frame = "lidar";
  pc.npoints = 3;
  pc.points = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  pc.nintensities = 3;
  pc.intensities = {1, 1, 1};
  message_seeds(i++, pc);
  sextant::pose2d_t pose{};
  pose.frame = "map";
  pose.child_frame = "base";
  message_seeds(i++, pose);
  sextant::pose3d_t pose3{};
  pose3.frame = "map";
  pose3.child_frame = "lidar";
  pose3.orientation[0] = 1;
  message_seeds(i++, pose3);
  sextant::scan_registration_t reg{};
  reg.frame = "odom";
  message_seeds(i++, reg);
  sextant::track_state_t track{};
  track.frame = "camera";
  track.units = "px";
  message_seeds(i++, track);
  sextant::wheel_ticks_t ticks{};
  ticks.frame = "base";
  ticks.left = 100;
  ticks.right = 101;
  message_seeds(i++, ticks);
}

void lcm_log_seeds() {
  const fs::path p = g_out / "lcm_log.tmp";
  {
    lcm::LogFile log(p.string(), "w");
    sextant::laser_scan_t scan{};
    scan.frame = "laser";
    scan.nranges = 3;
    scan.ranges = {1, 2, 3};
    const std::string a = encode(scan);
    sextant::pose2d_t pose{};
    pose.frame = "map";
    const std::string b = encode(pose);
    for (int k = 0; k < 3; ++k) {
      lcm::LogEvent ev{};
      ev.eventnum = k;
      ev.timestamp = 1000000 + 100000 * k;
      ev.channel = k == 1 ? "POSE_RECORDED" : "LIDAR_FRONT";
      const std::string& d = k == 1 ? b : a;
      ev.datalen = static_cast<int32_t>(d.size());
      ev.data = const_cast<char*>(d.data());
      log.writeEvent(&ev);
    }
  }
  const std::string bytes = slurp(p);
  fs::remove(p);
  put("lcm_log", "three_events.lcmlog", bytes);
  put("lcm_log", "truncated_tail.lcmlog", bytes.substr(0, bytes.size() - 5));
  put("lcm_log", "garbage_between.lcmlog", bytes.substr(0, 60) + "garbage" + bytes.substr(60));
}

void carmen_seeds(const std::string& log_path) {
  const std::string lines =
      "# CARMEN log\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"
      "PARAM laser_front_laser_max_range 50.0 nohost 0\n"
      "ODOM 0.1 0.2 0.3 0.0 0.0 0.0 976052857.337284 nohost 0.012\n"
      "FLASER 4 1.0 2.0 81.83 3.5 0.1 0.2 0.3 0.1 0.2 0.3 976052857.4 nohost 0.05\n"
      "ROBOTLASER1 0 -1.5708 3.14159 1.5708 81.9 0.01 0 3 1.0 2.0 3.0 0 0.1 0.2 0.3 0.1 0.2 0.3 0 "
      "0 "
      "0.5 0.5 0.5 976052857.5 nohost 0.06\n"
      "SYNC 976052857.6 nohost 0.07\n";
  put("carmen", "strict.clf", std::string(1, '\0') + lines);
  put("carmen", "lenient.clf", std::string(1, '\1') + lines + "FLASER 3 1.0 nan\n" + lines);
  put("carmen", "override.clf", std::string(1, '\3') + lines);
  if (!log_path.empty()) {
    // The first lines of a real log, recompressed as gzip and bzip2 by the system tools.
    const fs::path plain = g_out / "carmen_head.clf";
    const std::string cmd =
        "bzcat -f '" + log_path + "' 2>/dev/null | head -c 6000 | head -n -1 > '" + plain.string() +
        "' && gzip -kf9n '" + plain.string() + "' && bzip2 -kf9 '" + plain.string() + "'";
    if (std::system(cmd.c_str()) == 0) {
      put("carmen", "real_head.clf", std::string(1, '\1') + slurp(plain));
      put("carmen", "real_head.clf.gz", std::string(1, '\0') + slurp(plain.string() + ".gz"));
      put("carmen", "real_head.clf.bz2", std::string(1, '\0') + slurp(plain.string() + ".bz2"));
    }
    for (const char* ext : {"", ".gz", ".bz2"}) fs::remove(plain.string() + ext);
  }
}

void ros_map_seeds() {
  namespace mi = sextant::map_io;
  mi::GridMap map;
  map.resolution = 0.05;
  map.origin_x = -1.0;
  map.origin_y = 2.0;
  map.resize(6, 4, mi::kUnknown);
  for (int c = 0; c < 6; ++c) map.at(c, 0) = mi::kOccupied;
  map.at(2, 2) = mi::kFree;
  map.at(3, 2) = 40;
  const fs::path dir = g_out / "ros_map.tmp";
  fs::create_directories(dir);
  for (const auto mode : {mi::PixelMode::kTrinary, mi::PixelMode::kRaw, mi::PixelMode::kScale}) {
    mi::RosMapWriteOptions o;
    o.mode = mode;
    o.image_name = "map.pgm";
    if (!mi::write_ros_map(dir / "map.yaml", map, o).empty()) continue;
    const char* tag = mode == mi::PixelMode::kTrinary ? "trinary"
                      : mode == mi::PixelMode::kRaw   ? "raw"
                                                      : "scale";
    put("ros_map", std::string(tag) + ".map",
        slurp(dir / "map.yaml") + '\0' + slurp(dir / "map.pgm"));
  }
  const std::string yaml = "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 1\n";
  put("ros_map", "p2_negate.map", yaml + '\0' + "P2\n# ascii\n3 2\n255\n0 128 255\n254 205 1\n");
  put("ros_map", "p5_16bit.map", yaml + '\0' + std::string("P5 2 1 65535\n\x00\x10\xff\xff", 17));
  cv::Mat png(3, 4, CV_8UC1, cv::Scalar(205));
  png.at<std::uint8_t>(1, 1) = 0;
  std::vector<std::uint8_t> buf;
  cv::imencode(".png", png, buf);
  put("ros_map", "png.map",
      "image: map.pgm\nresolution: 0.05\norigin: [1, 2, 0.5]\nmode: trinary\n" +
          std::string(1, '\0') + std::string(buf.begin(), buf.end()));
  fs::remove_all(dir);
}

void octomap_seeds() {
  octomap::OcTree tree(0.1);
  for (int i = 0; i < 5; ++i) tree.updateNode(octomap::point3d(0.1f * i, 0.2f, -0.3f), i % 2 == 0);
  tree.insertRay(octomap::point3d(0, 0, 0), octomap::point3d(0.6f, 0.1f, 0.0f));
  std::ostringstream ot, bt;
  tree.write(ot);
  tree.writeBinary(bt);
  put("octomap", "tree.ot", '\0' + ot.str());
  put("octomap", "tree.bt", '\1' + bt.str());
  octomap::OcTree empty(0.05);
  std::ostringstream eot;
  empty.write(eot);
  put("octomap", "empty.ot", '\0' + eot.str());
}

void color_model_seeds() {
  namespace sb = sextant::ball_detector;
  using V = Eigen::Vector3d;
  using M = Eigen::Matrix3d;
  sb::ColorModel m;
  m.space = sb::ColorSpace::kYCrCb;
  m.threshold = 1.5;
  M c1 = M::Identity() * 40;
  c1(0, 1) = c1(1, 0) = 5;
  (void)m.mixture.set(2, std::array<double, 2>{0.4, 0.6},
                      std::array<V, 2>{V(100, 160, 110), V(80, 150, 100)},
                      std::array<M, 2>{c1, M::Identity() * 90});
  m.has_background = true;
  (void)m.background.set(1, std::array<double, 1>{1.0}, std::array<V, 1>{V(120, 128, 128)},
                         std::array<M, 1>{M::Identity() * 900});
  const fs::path p = g_out / "model.tmp";
  if (sextant::io::write_color_model(p.string(), m).empty())
    put("color_model", "two_class.txt", slurp(p));
  m.has_background = false;
  m.space = sb::ColorSpace::kHsv;
  if (sextant::io::write_color_model(p.string(), m).empty())
    put("color_model", "one_class.txt", slurp(p));
  fs::remove(p);
}

void point_cloud_seeds() {
  put("point_cloud", "ascii.pcd",
      std::string(1, '\0') +
          "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 "
          "4 4 4\n"
          "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA "
          "ascii\n"
          "0.1 0.2 0.3 10\n1 2 3 20\n-1 -2 -3 30\n");
  put("point_cloud", "normals.pcd",
      std::string(1, '\0') +
          "VERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F "
          "F\n"
          "COUNT 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0 0 0 1\n1 1 1 1 0 0\n");
  std::string bin;
  for (float v : {0.5f, 1.5f, 2.5f, -0.5f, -1.5f, -2.5f})
    bin.append(reinterpret_cast<const char*>(&v), 4);
  put("point_cloud", "binary.pcd",
      std::string(1, '\0') +
          "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT "
          "1\nPOINTS 2\n"
          "DATA binary\n" +
          bin);
  put("point_cloud", "ascii.ply",
      std::string(1, '\1') +
          "ply\nformat ascii 1.0\ncomment tiny\nelement vertex 3\nproperty float x\nproperty float "
          "y\n"
          "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face "
          "1\n"
          "property list uchar int vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 "
          "1\n3 0 1 2\n");
  put("point_cloud", "ascii.vtk",
      std::string(1, '\2') +
          "# vtk DataFile Version 3.0\ntiny cloud\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 "
          "0\n1 0 0\n"
          "0 1 0.5\nVERTICES 3 6\n1 0\n1 1\n1 2\n");
}

void config_seeds() {
  put("config", "all_types.conf",
      "# a daemon config\nresolution = 0.1\nbeams = 720   # beams\nstamp = -5\nenabled = yes\n"
      "frame = \"laser \\\"front\\\" # 1\"\nchannel = LIDAR_FRONT\n");
  put("config", "bad_value.conf", "resolution = 5\n");
  put("config", "printed.conf",
      "# [m] a double\nresolution = 0.05\n# an int\nbeams = 360\nenabled = off\nframe = \"\"\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [CARMEN_LOG]\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  fs::create_directories(g_out);
  lcm_message_seeds();
  lcm_log_seeds();
  carmen_seeds(argc > 2 ? argv[2] : "");
  ros_map_seeds();
  octomap_seeds();
  color_model_seeds();
  point_cloud_seeds();
  config_seeds();
  std::printf("seeds written to %s\n", g_out.c_str());
  return 0;
}
