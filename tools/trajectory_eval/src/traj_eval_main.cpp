// sextant-traj-eval: reference trajectories for Radish raw logs, and ATE/RPE scoring of an
// estimated trajectory (TUM files, as evo reads them), with an optional PNG over a map.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "sextant/io/params.hpp"
#include "sextant/io/ros_map.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"
#include "sextant/trajectory_eval/trajectory.hpp"
#include "sextant/trajectory_eval/trajectory_metrics.hpp"
#include "sextant/trajectory_eval/trajectory_png.hpp"

namespace te = sextant::trajectory_eval;

namespace {

constexpr double kPi = 3.14159265358979323846;

constexpr const char* kProgram = "sextant-traj-eval";

constexpr const char* kAbout =
    "Two commands:\n"
    "  reference: reference base poses of the raw scans matched to corrected scans by identical\n"
    "    ranges (timestamps = raw ipc times); optionally the raw odometry at the same scans,\n"
    "    aligned to the first reference pose.\n"
    "  score: ATE and RPE (translation, heading) of an estimate against a reference, poses\n"
    "    associated by nearest time; optionally a PNG of both over a map.\n"
    "TUM files (t x y z qx qy qz qw), as evo reads them. Exit status: 0 done, 1 an input or\n"
    "output failed, 2 bad command line.";
constexpr const char* kReferenceAbout =
    "Writes the reference base poses of a Radish raw log's scans that match a corrected-log scan\n"
    "by identical ranges (timestamps = raw ipc times) as a TUM file; optionally the raw odometry\n"
    "at the same scans, aligned to the first reference pose. --raw, --corrected and --out are\n"
    "required. Exit status: 0 done, 1 an input or output failed, 2 bad command line.";
constexpr const char* kScoreAbout =
    "ATE and RPE (translation, heading) of an estimated TUM trajectory against a reference one,\n"
    "poses associated by nearest time; optionally a PNG of both over a map. --estimate and\n"
    "--reference are required. Exit status: 0 done, 1 an input or output failed, 2 bad command\n"
    "line.";

struct ReferenceArgs {
  std::string raw, corrected, out, odometry_out;
};
struct ScoreArgs {
  std::string estimate, reference, png, map;
  double max_dt = 0.02;   // [s]
  std::size_t delta = 1;  // [pairs]
};

void add_reference_params(sextant::io::ParamTable& p, ReferenceArgs& a) {
  p.add("raw", "Radish raw log, LOG.clf or LOG.clf.bz2 (required)", &a.raw);
  p.add("corrected", "its corrected log, LOG-corrected.log.gz (required)", &a.corrected);
  p.add("out", "reference trajectory to write, REF.tum (required)", &a.out);
  p.add("odometry_out", "raw odometry at the same scans to write, ODOM.tum; \"\" = don't",
        &a.odometry_out);
}

void add_score_params(sextant::io::ParamTable& p, ScoreArgs& a) {
  p.add("estimate", "estimated trajectory, EST.tum (required)", &a.estimate);
  p.add("reference", "reference trajectory, REF.tum (required)", &a.reference);
  // Upper bound: the association works in microseconds (int64).
  p.add("max_dt", "poses are associated by nearest time within this [s]", &a.max_dt, 0.0, 1e9);
  p.add("delta", "RPE over pose pairs this many associated poses apart", &a.delta, 1,
        static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max()));
  p.add("png", "map + reference (green) + estimate (red) to this file (needs --map); \"\" = don't",
        &a.png);
  p.add("map", "ROS map (MAP.yaml) under the PNG", &a.map);
}

[[noreturn]] void command_line_error(const std::string& program, const std::string& what) {
  std::fprintf(stderr, "%s: command line: %s\n", program.c_str(), what.c_str());
  std::exit(2);
}

int fail(const std::string& e) {
  std::fprintf(stderr, "error: %s\n", e.c_str());
  return 1;
}

// argv[0] is the command word: the table's parser starts at argv[1].
int reference_mode(int argc, char** argv) {
  const std::string program = std::string(kProgram) + " reference";
  ReferenceArgs args;
  sextant::io::ParamTable p;
  add_reference_params(p, args);
  sextant::io::parse_command_line_or_exit(p, argc, argv, program, kReferenceAbout);
  if (args.raw.empty() || args.corrected.empty() || args.out.empty())
    command_line_error(program, "--raw, --corrected and --out are required (see --help)");
  te::RadishRun run;
  if (std::string e = te::load_radish_run(args.raw, args.corrected, run); !e.empty())
    return fail(e);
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
  if (std::string e = te::write_tum(args.out, ref); !e.empty()) return fail(e);
  if (!args.odometry_out.empty()) {
    if (std::string e = te::write_tum(args.odometry_out, odo); !e.empty()) return fail(e);
  }
  std::printf("%zu reference poses (of %zu corrected scans, %zu raw scans) written to %s\n",
              ref.size(), run.corrected.front_scans.size(), run.raw.front_scans.size(),
              args.out.c_str());
  return 0;
}

int score_mode(int argc, char** argv) {
  const std::string program = std::string(kProgram) + " score";
  ScoreArgs a;
  sextant::io::ParamTable p;
  add_score_params(p, a);
  sextant::io::parse_command_line_or_exit(p, argc, argv, program, kScoreAbout);
  if (a.estimate.empty() || a.reference.empty())
    command_line_error(program, "--estimate and --reference are required (see --help)");
  if (!a.png.empty() && a.map.empty()) command_line_error(program, "--png needs --map");
  te::Trajectory est, ref, e2, r2;
  if (std::string e = te::read_tum(a.estimate, est); !e.empty()) return fail(e);
  if (std::string e = te::read_tum(a.reference, ref); !e.empty()) return fail(e);
  te::associate_by_time(est, ref, static_cast<std::int64_t>(std::llround(a.max_dt * 1e6)), e2, r2);
  if (e2.empty())
    return fail(a.estimate + ": no pose within --max-dt of any pose of " + a.reference);
  const te::TrajectoryErrors m = te::compare_trajectories(e2, r2, a.delta);
  std::printf("associated %zu of %zu reference poses\n", r2.size(), ref.size());
  auto line = [](const char* name, const te::ErrorStats& s, double scale, const char* unit) {
    std::printf("%-16s rmse %.4f  mean %.4f  median %.4f  max %.4f %s  (n=%zu)\n", name,
                s.rmse * scale, s.mean * scale, s.median * scale, s.max * scale, unit, s.count);
  };
  line("ATE translation", m.ate_translation, 1.0, "m");
  line("ATE heading", m.ate_heading, 180.0 / kPi, "deg");
  line("RPE translation", m.rpe_translation, 1.0, "m");
  line("RPE heading", m.rpe_heading, 180.0 / kPi, "deg");
  if (!a.png.empty()) {
    sextant::map_io::GridMap map;
    if (std::string e = sextant::map_io::read_ros_map(a.map, map); !e.empty()) return fail(e);
    if (std::string e = te::write_trajectory_png(a.png, map, r2, e2); !e.empty()) return fail(e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc < 2 ? std::string() : argv[1];
  if (cmd == "reference") return reference_mode(argc - 1, argv + 1);
  if (cmd == "score") return score_mode(argc - 1, argv + 1);
  if (cmd == "--help" || cmd == "-h") {
    ReferenceArgs r;
    ScoreArgs s;
    sextant::io::ParamTable rp, sp;
    add_reference_params(rp, r);
    add_score_params(sp, s);
    std::printf(
        "usage: %s reference [options]\n       %s score [options]\n\n%s\n\nreference options "
        "(--key=value or --key value; --config FILE, --print-config, --help):\n%s\nscore "
        "options:\n%s",
        kProgram, kProgram, kAbout, rp.help().c_str(), sp.help().c_str());
    return 0;
  }
  command_line_error(
      kProgram, cmd.empty()
                    ? std::string("missing command (reference or score; see --help)")
                    : "unknown command '" + cmd + "' (expected reference or score; see --help)");
}
