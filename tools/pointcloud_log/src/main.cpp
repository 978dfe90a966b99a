// sextant-pointcloud-log: a folder of point-cloud files (PCD/PLY/VTK, sorted by name) -> a
// standard LCM event log of sextant::point_cloud_t (channel POINTS), optionally with ground
// truth sextant::pose3d_t (GROUND_TRUTH_3D), replayable by lcm-logplayer / sextant-logplayer
// and by the daemons' lockstep mode. sextant-lidar3d-sim writes such a log itself (--lcm).
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>
#include <vector>

#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "sextant/pointcloud_log/cloud_sequence.hpp"

namespace pl = sextant::pointcloud_log;

namespace {

constexpr const char* kHelp = R"(usage: sextant-pointcloud-log [options] FOLDER OUT.lcmlog

Writes every .pcd (ascii/binary), .ply (ascii) and .vtk (legacy ascii) file of FOLDER, sorted by
file name, as one sextant::point_cloud_t each into a standard LCM event log.
(For simulated 3D sweeps use sextant-lidar3d-sim --lcm: it writes this kind of log itself.)

options (defaults in brackets):
  --rate HZ            cloud k at start + k / HZ seconds [10]
  --start-utime US     time of the first cloud [us] [1700000000000000, as sextant-sim]
  --timestamps FILE    times instead of --rate: one line per cloud, "SECONDS" in file-name
                       order or "FILENAME SECONDS"; must increase in file-name order
  --poses FILE         ground truth: TUM lines "t x y z qx qy qz qw", one per cloud in file-name
                       order (t unused), written as sextant::pose3d_t at the cloud's time
  --channel NAME       point-cloud channel [POINTS]
  --truth-channel NAME ground-truth channel [GROUND_TRUTH_3D]
  --frame NAME         point_cloud_t.frame and the truth's child_frame [lidar]
  --truth-frame NAME   the truth's frame [map]
  --quiet              no progress on stderr
  --help
Exit status: 0 ok, 1 unreadable/bad input file or failed write (message names the file and
line), 2 bad command line. The log is written to OUT.lcmlog.partial and renamed when complete.
)";

int usage_error(const std::string& what) {
  std::fprintf(stderr, "sextant-pointcloud-log: %s (see --help)\n", what.c_str());
  return 2;
}
int input_error(const std::string& what) {
  std::fprintf(stderr, "sextant-pointcloud-log: %s\n", what.c_str());
  return 1;
}

bool write_event(lcm_eventlog_t* log, std::int64_t utime, const std::string& channel,
                 const std::vector<std::uint8_t>& buf) {
  lcm_eventlog_event_t ev{};
  ev.timestamp = utime;
  ev.channellen = static_cast<std::int32_t>(channel.size());
  ev.channel = const_cast<char*>(channel.c_str());
  ev.datalen = static_cast<std::int32_t>(buf.size());
  ev.data = const_cast<std::uint8_t*>(buf.data());
  return lcm_eventlog_write_event(log, &ev) == 0;
}

template <class Msg>
void encode(const Msg& m, std::vector<std::uint8_t>& buf) {
  buf.resize(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(buf.data(), 0, static_cast<int>(buf.size()));
}

}  // namespace

int main(int argc, char** argv) {
  double rate = 10.0;
  std::int64_t start_utime = 1'700'000'000'000'000;
  std::string timestamps, poses_file, channel = "POINTS", truth_channel = "GROUND_TRUTH_3D",
                                      frame = "lidar", truth_frame = "map";
  bool quiet = false;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "--rate") {
      char* end = nullptr;
      if (!value(v)) return usage_error("--rate needs a value");
      rate = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(rate > 0.0) || !std::isfinite(rate))
        return usage_error("--rate: '" + v + "' is not a positive number");
    } else if (a == "--start-utime") {
      if (!value(v)) return usage_error("--start-utime needs a value");
      char* end = nullptr;
      start_utime = std::strtoll(v.c_str(), &end, 10);
      if (*end != '\0' || v.empty())
        return usage_error("--start-utime: '" + v + "' is not an integer");
    } else if (a == "--timestamps") {
      if (!value(timestamps)) return usage_error("--timestamps needs a file");
    } else if (a == "--poses") {
      if (!value(poses_file)) return usage_error("--poses needs a file");
    } else if (a == "--channel") {
      if (!value(channel) || channel.empty()) return usage_error("--channel needs a name");
    } else if (a == "--truth-channel") {
      if (!value(truth_channel) || truth_channel.empty())
        return usage_error("--truth-channel needs a name");
    } else if (a == "--frame") {
      if (!value(frame)) return usage_error("--frame needs a name");
    } else if (a == "--truth-frame") {
      if (!value(truth_frame)) return usage_error("--truth-frame needs a name");
    } else if (a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option or missing value: " + a);
    } else {
      args.push_back(a);
    }
  }
  if (args.size() != 2) return usage_error("need FOLDER and OUT.lcmlog");
  if (channel == truth_channel) return usage_error("--channel and --truth-channel must differ");

  std::vector<std::string> files;
  if (auto e = pl::list_cloud_files(args[0], files); !e.empty()) return input_error(e);
  std::vector<std::int64_t> utimes(files.size());
  if (!timestamps.empty()) {
    if (auto e = pl::read_timestamps(timestamps, files, utimes); !e.empty()) return input_error(e);
  } else {
    for (std::size_t k = 0; k < files.size(); ++k)
      utimes[k] = start_utime +
                  static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / rate));
  }
  std::vector<pl::Pose3> truth;
  if (!poses_file.empty()) {
    if (auto e = pl::read_tum_poses(poses_file, files.size(), truth); !e.empty())
      return input_error(e);
  }

  const std::string out = args[1], partial = args[1] + ".partial";
  lcm_eventlog_t* log = lcm_eventlog_create(partial.c_str(), "w");
  if (log == nullptr) return input_error(partial + ": cannot write");
  auto fail = [&](const std::string& what) {
    lcm_eventlog_destroy(log);
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    return input_error(what);
  };
  sextant::pointcloud_io::PointCloud cloud;
  sextant::point_cloud_t msg{};
  msg.frame = frame;
  std::vector<std::uint8_t> buf;
  std::size_t total = 0;
  for (std::size_t k = 0; k < files.size(); ++k) {
    if (auto e = sextant::pointcloud_io::read_point_cloud(files[k], cloud); !e.empty())
      return fail(e);
    if (cloud.points.size() > static_cast<std::size_t>(INT32_MAX / 3))
      return fail(files[k] + ":0: too many points for point_cloud_t");
    msg.utime = utimes[k];
    msg.npoints = static_cast<std::int32_t>(cloud.points.size());
    msg.points.resize(cloud.points.size());
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const auto& p = cloud.points[i];
      msg.points[i] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z())};
    }
    const bool with_i = cloud.intensities.size() == cloud.points.size() && !cloud.points.empty();
    msg.nintensities = with_i ? msg.npoints : 0;
    msg.intensities.assign(with_i ? cloud.intensities.begin() : cloud.intensities.end(),
                           cloud.intensities.end());
    if (!truth.empty()) {
      sextant::pose3d_t pose{};
      pose.utime = utimes[k];
      pose.frame = truth_frame;
      pose.child_frame = frame;
      for (int j = 0; j < 3; ++j) pose.position[j] = truth[k].position[j];
      pose.orientation[0] = truth[k].orientation.w();
      pose.orientation[1] = truth[k].orientation.x();
      pose.orientation[2] = truth[k].orientation.y();
      pose.orientation[3] = truth[k].orientation.z();
      encode(pose, buf);
      if (!write_event(log, pose.utime, truth_channel, buf))
        return fail(partial + ": write failed");
    }
    encode(msg, buf);
    if (!write_event(log, msg.utime, channel, buf)) return fail(partial + ": write failed");
    total += cloud.points.size();
    if (!quiet)
      std::fprintf(stderr, "\rcloud %zu/%zu: %s (%zu points)", k + 1, files.size(),
                   files[k].c_str(), cloud.points.size());
  }
  if (!quiet) std::fprintf(stderr, "\n");
  lcm_eventlog_destroy(log);
  std::error_code ec;
  std::filesystem::rename(partial, out, ec);
  if (ec) return input_error(out + ": cannot rename from " + partial + ": " + ec.message());
  std::printf("%zu clouds, %zu points -> %s (%s%s%s)\n", files.size(), total, out.c_str(),
              channel.c_str(), truth.empty() ? "" : ", ",
              truth.empty() ? "" : truth_channel.c_str());
  return 0;
}
