// sextant-pointcloud-log: a folder of point-cloud files (PCD/PLY/VTK, sorted by name) -> a
// standard LCM event log of sextant::point_cloud_t (channel POINTS), optionally with ground
// truth sextant::pose3d_t (GROUND_TRUTH_3D), replayable by lcm-logplayer / sextant-logplayer
// and by the daemons' lockstep mode. sextant-lidar3d-sim writes such a log itself (--lcm).
#include <lcm/eventlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"
#include "sextant/pointcloud_log/cloud_sequence.hpp"

namespace pl = sextant::pointcloud_log;

namespace {

constexpr const char* kAbout =
    "Writes every .pcd (ascii/binary), .ply (ascii) and .vtk (legacy ascii) file of <folder>,\n"
    "sorted by file name, as one sextant::point_cloud_t each into a standard LCM event log\n"
    "<out> (written to <out>.partial and renamed when complete). For simulated 3D sweeps use\n"
    "sextant-lidar3d-sim --lcm: it writes this kind of log itself.\n"
    "Exit status: 0 ok, 1 unreadable/bad input file or failed write (message names the file and\n"
    "line), 2 bad command line.";

struct Options {
  std::string folder, out;
  double rate = 10.0;                                // [Hz]
  std::int64_t start_utime = 1'700'000'000'000'000;  // [us] as sextant-sim
  std::string timestamps, poses, channel = "POINTS", truth_channel = "GROUND_TRUTH_3D",
                                 frame = "lidar", truth_frame = "map";
  bool quiet = false;
};

void add_params(sextant::io::ParamTable& p, Options& o) {
  p.add_positional("folder", "folder of point-cloud files", &o.folder);
  p.add_positional("out", "the LCM log to write", &o.out);
  p.add("rate", "cloud k at --start-utime + k / rate seconds [Hz]", &o.rate, 1e-6, 1e6);
  p.add("start_utime", "time of the first cloud [us]", &o.start_utime, INT64_MIN, INT64_MAX);
  p.add("timestamps",
        "times instead of --rate: one line per cloud, \"SECONDS\" in file-name order or "
        "\"FILENAME SECONDS\"; must increase in file-name order",
        &o.timestamps);
  p.add("poses",
        "ground truth: TUM lines \"t x y z qx qy qz qw\", one per cloud in file-name order (t "
        "unused), written as sextant::pose3d_t at the cloud's time",
        &o.poses);
  p.add_channel("channel", "point-cloud channel", &o.channel);
  p.add_channel("truth_channel", "ground-truth channel", &o.truth_channel);
  p.add("frame", "point_cloud_t.frame and the truth's child_frame", &o.frame);
  p.add("truth_frame", "the truth's frame", &o.truth_frame);
  p.add("quiet", "no progress on stderr", &o.quiet);
}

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
  Options opt;
  sextant::io::ParamTable params;
  add_params(params, opt);
  sextant::io::parse_command_line_or_exit(params, argc, argv, "sextant-pointcloud-log", kAbout);
  const double rate = opt.rate;
  const std::int64_t start_utime = opt.start_utime;
  const std::string &timestamps = opt.timestamps, &poses_file = opt.poses, &channel = opt.channel,
                    &truth_channel = opt.truth_channel, &frame = opt.frame,
                    &truth_frame = opt.truth_frame;
  const bool quiet = opt.quiet;
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const std::vector<std::string> args = {opt.folder, opt.out};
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
    // Redrawn in place on a terminal; one line per cloud when stderr is a file or a pipe.
    if (!quiet)
      std::fprintf(stderr,
                   tty ? "\rcloud %zu/%zu: %s (%zu points)" : "cloud %zu/%zu: %s (%zu points)\n",
                   k + 1, files.size(), files[k].c_str(), cloud.points.size());
  }
  if (!quiet && tty) std::fprintf(stderr, "\n");
  lcm_eventlog_destroy(log);
  std::error_code ec;
  std::filesystem::rename(partial, out, ec);
  if (ec) return input_error(out + ": cannot rename from " + partial + ": " + ec.message());
  std::printf("%zu clouds, %zu points -> %s (%s%s%s)\n", files.size(), total, out.c_str(),
              channel.c_str(), truth.empty() ? "" : ", ",
              truth.empty() ? "" : truth_channel.c_str());
  return 0;
}
