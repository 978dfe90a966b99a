// sextant-traj-eval: reference trajectories for Radish raw logs, and ATE/RPE scoring of an
// estimated trajectory (TUM files, as evo reads them), with an optional PNG over a map.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sextant/io/ros_map.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"
#include "sextant/trajectory_eval/trajectory.hpp"
#include "sextant/trajectory_eval/trajectory_metrics.hpp"
#include "sextant/trajectory_eval/trajectory_png.hpp"

namespace te = sextant::trajectory_eval;

namespace {

constexpr double kPi = 3.14159265358979323846;

void usage(FILE* out) {
  std::fprintf(
      out,
      "usage:\n"
      "  sextant-traj-eval reference --raw LOG.clf[.bz2] --corrected LOG-corrected.log.gz --out "
      "REF.tum\n"
      "                              [--odometry-out ODOM.tum]\n"
      "      Reference base poses of the raw scans matched to corrected scans by identical ranges\n"
      "      (timestamps = raw ipc times); optionally the raw odometry at the same scans, aligned\n"
      "      to the first reference pose.\n"
      "  sextant-traj-eval score --estimate EST.tum --reference REF.tum [--max-dt S] [--delta N]\n"
      "                          [--png OUT.png --map MAP.yaml]\n"
      "      ATE and RPE (translation, heading) of EST against REF, poses associated by nearest\n"
      "      time within --max-dt seconds (default 0.02), RPE over --delta pairs (default 1).\n");
}

int fail(const std::string& e) {
  std::fprintf(stderr, "error: %s\n", e.c_str());
  return 1;
}

int reference_mode(int argc, char** argv) {
  std::string raw, corrected, out, odo_out;
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help") {
      usage(stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "error: %s needs a value\n", k.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (k == "--raw")
      raw = v;
    else if (k == "--corrected")
      corrected = v;
    else if (k == "--out")
      out = v;
    else if (k == "--odometry-out")
      odo_out = v;
    else {
      std::fprintf(stderr, "error: unknown option %s (see --help)\n", k.c_str());
      return 2;
    }
  }
  if (raw.empty() || corrected.empty() || out.empty()) {
    std::fprintf(stderr, "error: reference needs --raw, --corrected and --out (see --help)\n");
    return 2;
  }
  te::RadishRun run;
  if (std::string e = te::load_radish_run(raw, corrected, run); !e.empty()) return fail(e);
  te::Trajectory ref, odo;
  std::optional<te::Pose2> ref0, odom0;
  for (std::size_t i = 0; i < run.reference.size(); ++i) {
    if (!run.reference[i]) continue;
    const auto& s = run.raw.front_scans[i];
    const te::Pose2 r = *run.reference[i];
    const te::Pose2 o{s.robot_pose.x, s.robot_pose.y, s.robot_pose.theta};
    if (!ref0) {
      ref0 = r;
      odom0 = o;
    }
    ref.push_back({s.stamp.utime, r.x, r.y, r.theta});
    const te::Pose2 a =
        sextant::particle_filter::compose(*ref0, sextant::particle_filter::between(*odom0, o));
    odo.push_back({s.stamp.utime, a.x, a.y, a.theta});
  }
  if (std::string e = te::write_tum(out, ref); !e.empty()) return fail(e);
  if (!odo_out.empty()) {
    if (std::string e = te::write_tum(odo_out, odo); !e.empty()) return fail(e);
  }
  std::printf("%zu reference poses (of %zu corrected scans, %zu raw scans) written to %s\n",
              ref.size(), run.corrected.front_scans.size(), run.raw.front_scans.size(),
              out.c_str());
  return 0;
}

int score_mode(int argc, char** argv) {
  std::string est_path, ref_path, png, map_path;
  double max_dt = 0.02;
  long delta = 1;
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help") {
      usage(stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "error: %s needs a value\n", k.c_str());
      return 2;
    }
    const char* v = argv[++i];
    char* end = nullptr;
    if (k == "--estimate")
      est_path = v;
    else if (k == "--reference")
      ref_path = v;
    else if (k == "--png")
      png = v;
    else if (k == "--map")
      map_path = v;
    else if (k == "--max-dt") {
      max_dt = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(max_dt >= 0.0)) {
        std::fprintf(stderr, "error: --max-dt: bad value '%s'\n", v);
        return 2;
      }
    } else if (k == "--delta") {
      delta = std::strtol(v, &end, 10);
      if (end == v || *end != '\0' || delta < 1) {
        std::fprintf(stderr, "error: --delta: bad value '%s'\n", v);
        return 2;
      }
    } else {
      std::fprintf(stderr, "error: unknown option %s (see --help)\n", k.c_str());
      return 2;
    }
  }
  if (est_path.empty() || ref_path.empty()) {
    std::fprintf(stderr, "error: score needs --estimate and --reference (see --help)\n");
    return 2;
  }
  if (!png.empty() && map_path.empty()) {
    std::fprintf(stderr, "error: --png needs --map\n");
    return 2;
  }
  te::Trajectory est, ref, e2, r2;
  if (std::string e = te::read_tum(est_path, est); !e.empty()) return fail(e);
  if (std::string e = te::read_tum(ref_path, ref); !e.empty()) return fail(e);
  te::associate_by_time(est, ref, static_cast<std::int64_t>(std::llround(max_dt * 1e6)), e2, r2);
  if (e2.empty()) return fail(est_path + ": no pose within --max-dt of any pose of " + ref_path);
  const te::TrajectoryErrors m = te::compare_trajectories(e2, r2, static_cast<std::size_t>(delta));
  std::printf("associated %zu of %zu reference poses\n", r2.size(), ref.size());
  auto line = [](const char* name, const te::ErrorStats& s, double scale, const char* unit) {
    std::printf("%-16s rmse %.4f  mean %.4f  median %.4f  max %.4f %s  (n=%zu)\n", name,
                s.rmse * scale, s.mean * scale, s.median * scale, s.max * scale, unit, s.count);
  };
  line("ATE translation", m.ate_translation, 1.0, "m");
  line("ATE heading", m.ate_heading, 180.0 / kPi, "deg");
  line("RPE translation", m.rpe_translation, 1.0, "m");
  line("RPE heading", m.rpe_heading, 180.0 / kPi, "deg");
  if (!png.empty()) {
    sextant::map_io::GridMap map;
    if (std::string e = sextant::map_io::read_ros_map(map_path, map); !e.empty()) return fail(e);
    if (std::string e = te::write_trajectory_png(png, map, r2, e2); !e.empty()) return fail(e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h") {
    usage(stdout);
    return 0;
  }
  if (cmd == "reference") return reference_mode(argc, argv);
  if (cmd == "score") return score_mode(argc, argv);
  std::fprintf(stderr, "error: unknown command '%s' (expected reference or score; see --help)\n",
               cmd.c_str());
  return 2;
}
