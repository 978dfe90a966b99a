// The "no return" code of a CARMEN log (datasets::NoReturnDetector): detected on synthetic
// logs written with each code lasers use, and the map of a real log rewritten with a 32.77 m
// code against the map of the original.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/trajectory_eval/map_from_log.hpp"

namespace ds = sextant::datasets;
namespace fs = std::filesystem;

namespace {

std::string out_path(const std::string& name) {
  fs::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

struct SyntheticLog {
  std::string path;
  std::size_t code_readings = 0;  // beams written with the no-return code
};

// 200 FLASER scans of 180 beams: real readings uniform in [0.3, 20] m with 2 decimals, 10 % of
// the beams (seeded) the no-return `code` ("" = none). `extra` lines go first (PARAMs).
SyntheticLog write_log(const std::string& name, const std::string& code,
                       const std::string& extra = "", const std::string& real_top = "") {
  SyntheticLog log;
  log.path = out_path(name);
  std::ofstream f(log.path);
  f << extra;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> range(0.3, 20.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  char buf[32];
  for (int k = 0; k < 200; ++k) {
    f << "FLASER 180";
    for (int i = 0; i < 180; ++i) {
      if (!code.empty() && u(rng) < 0.1) {
        f << ' ' << code;
        ++log.code_readings;
      } else if (k == 0 && i == 0 && !real_top.empty()) {
        f << ' ' << real_top;
      } else {
        std::snprintf(buf, sizeof(buf), " %.2f", range(rng));
        f << buf;
      }
    }
    std::snprintf(buf, sizeof(buf), " %.6f", 1000.0 + 0.1 * k);
    f << " 1.0 2.0 0.5 1.0 2.0 0.5" << buf << " host " << 0.1 * k << "\n";
  }
  return log;
}

double as_float(double v) { return static_cast<double>(static_cast<float>(v)); }

std::size_t no_return_beams(const ds::CarmenLog& log) {
  std::size_t n = 0;
  for (const auto& s : log.front_scans) {
    for (const float r : s.ranges) n += r >= static_cast<float>(s.max_range) ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST(CarmenNoReturn, DetectsEachCodeFromThePeakAtTheTopOfTheRange) {
  for (const char* code : {"32.77", "50.0", "51.15"}) {
    SCOPED_TRACE(code);
    const SyntheticLog written = write_log(std::string("code_") + code + ".clf", code);
    ds::CarmenLog log;
    ASSERT_EQ(ds::read_carmen_log(written.path, log), "");
    EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kPeak) << log.no_return.describe();
    EXPECT_EQ(log.no_return.range, as_float(std::stod(code)));
    EXPECT_EQ(log.no_return.peak_readings, written.code_readings);
    EXPECT_NE(log.no_return.describe().find(code), std::string::npos) << log.no_return.describe();
    for (const auto& s : log.front_scans) ASSERT_EQ(s.max_range, as_float(std::stod(code)));
    // Exactly the beams written with the code are no-return; every real reading stays a hit.
    EXPECT_EQ(no_return_beams(log), written.code_readings);
  }
}

TEST(CarmenNoReturn, ASpreadPeakTakesItsSmallestReading) {
  // infinite-corridor-corrected: its no-return readings spread over 51.01-51.16 m.
  const SyntheticLog a = write_log("spread_a.clf", "51.16");
  std::ifstream in(a.path);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  std::size_t at = 0;
  int k = 0;
  while ((at = s.find(" 51.16 ", at)) != std::string::npos) {
    s.replace(at, 7, k++ % 3 == 0 ? " 51.06 " : " 51.11 ");
  }
  const std::string path = out_path("spread.clf");
  std::ofstream(path) << s;
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(path, log), "");
  EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kPeak);
  EXPECT_EQ(log.no_return.range, as_float(51.06));
  EXPECT_EQ(no_return_beams(log), a.code_readings);
}

TEST(CarmenNoReturn, CarmenDefaultCodeAndNoCodeLeaveRecordsAsTheyWere) {
  for (const char* code : {"81.91", ""}) {
    SCOPED_TRACE(code);
    // Without a code the largest real reading (23.5 m) stands alone: not a peak.
    const SyntheticLog written =
        write_log(std::string("default_") + code + ".clf", code, "", "23.50");
    ds::CarmenLog log;
    ASSERT_EQ(ds::read_carmen_log(written.path, log), "");
    EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kCarmenDefault)
        << log.no_return.describe();
    EXPECT_EQ(log.no_return.range, ds::kCarmenNoReturnRange);
    for (const auto& s : log.front_scans) ASSERT_EQ(s.max_range, ds::kCarmenNoReturnRange);
    EXPECT_EQ(no_return_beams(log), written.code_readings);
  }
}

TEST(CarmenNoReturn, ParamIsUsedWithoutAPeakAndAPeakWinsOverIt) {
  const std::string param = "PARAM robot_front_laser_max 40.0 nohost 0\n";
  {
    const SyntheticLog written = write_log("param.clf", "", param);
    ds::CarmenLog log;
    ASSERT_EQ(ds::read_carmen_log(written.path, log), "");
    EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kParam);
    EXPECT_EQ(log.no_return.param, "robot_front_laser_max");
    EXPECT_EQ(log.front_scans.front().max_range, 40.0);
  }
  {
    const SyntheticLog written = write_log("param_peak.clf", "32.77", param);
    ds::CarmenLog log;
    ASSERT_EQ(ds::read_carmen_log(written.path, log), "");
    EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kPeak);
    EXPECT_EQ(log.no_return.range, as_float(32.77));
  }
}

TEST(CarmenNoReturn, OverrideAppliesToReadLogAndToTheStreamingReader) {
  const SyntheticLog written = write_log("override.clf", "32.77");
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(written.path, log, ds::ReadPolicy::kStrict, 15.0), "");
  EXPECT_EQ(log.no_return.source, ds::NoReturnCode::Source::kOverride);
  EXPECT_EQ(log.front_scans.back().max_range, 15.0);

  ds::CarmenReader reader(written.path);
  reader.set_no_return_range(32.77);
  ds::CarmenRecord rec;
  std::size_t scans = 0, code = 0;
  while (reader.next(rec)) {
    ASSERT_EQ(rec.laser.max_range, as_float(32.77));
    for (const float r : rec.laser.ranges)
      code += r >= static_cast<float>(rec.laser.max_range) ? 1 : 0;
    ++scans;
  }
  EXPECT_EQ(scans, 200u);
  EXPECT_EQ(code, written.code_readings);
}

TEST(CarmenNoReturn, ScanStampProblemsNameFileAndLine) {
  const SyntheticLog good = write_log("stamps_good.clf", "");
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(good.path, log), "");
  EXPECT_EQ(ds::scan_stamp_problem(log.front_scans, log.front_lines, good.path), "");

  auto rewritten = [&](const char* name, auto stamp_of) {
    std::ifstream in(good.path);
    const std::string path = out_path(name);
    std::ofstream f(path);
    f << "# comment\n";
    std::string line;
    int k = 0;
    while (std::getline(in, line)) {
      std::istringstream t(line);
      std::string tok, out;
      std::vector<std::string> v;
      while (t >> tok) v.push_back(tok);
      v[v.size() - 3] = stamp_of(k++);
      for (const auto& x : v) out += x + " ";
      f << out << "\n";
    }
    return path;
  };
  const std::string zero = rewritten("stamps_zero.clf", [](int) { return std::string("0"); });
  ASSERT_EQ(ds::read_carmen_log(zero, log = {}), "");
  const std::string z = ds::scan_stamp_problem(log.front_scans, log.front_lines, zero);
  EXPECT_NE(z.find(zero + ":2:"), std::string::npos) << z;
  EXPECT_NE(z.find("every scan stamp is 0"), std::string::npos) << z;

  // "%g" keeps 6 significant digits: 1.01893e+09 steps by 10,000 s.
  const std::string six = rewritten("stamps_six.clf", [](int k) {
    char b[32];
    std::snprintf(b, sizeof(b), "%g", 1018930000.0 + 0.1 * k);
    return std::string(b);
  });
  ASSERT_EQ(ds::read_carmen_log(six, log = {}), "");
  const std::string w = ds::scan_stamp_problem(log.front_scans, log.front_lines, six);
  EXPECT_NE(w.find(six + ":3:"), std::string::npos) << w;
  EXPECT_NE(w.find("too few significant digits"), std::string::npos) << w;
}

// csail-corrected with every reading >= 32.77 m written as "32.77" (a laser whose no-return code
// is 32.77 m reports nothing beyond it) maps like the original: with the code detected the
// agreement is >= 0.999; read with CARMEN's 81.8 m rule those beams are traced as free space
// (max range 30 m) and the agreement drops.
TEST(CarmenNoReturn, LogRewrittenWithA3277CodeMapsLikeTheOriginal) {
  const std::string original =
      std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/csail-corrected.log.gz";
  if (!fs::exists(original)) GTEST_SKIP() << "missing " << original;
  gzFile in = gzopen(original.c_str(), "rb");
  ASSERT_NE(in, nullptr);
  const std::string path = out_path("csail-32.77.log");
  std::ofstream f(path);
  char buf[1 << 16];
  std::size_t rewritten = 0;
  while (gzgets(in, buf, sizeof(buf)) != nullptr) {
    std::string line(buf);
    if (line.rfind("FLASER ", 0) != 0) {
      f << line;
      continue;
    }
    std::istringstream t(line);
    std::vector<std::string> v;
    std::string tok;
    while (t >> tok) v.push_back(tok);
    const int n = std::stoi(v[1]);
    for (int i = 0; i < n; ++i) {
      if (std::stod(v[2 + i]) >= 32.77) {
        v[2 + i] = "32.77";
        ++rewritten;
      }
    }
    for (std::size_t i = 0; i < v.size(); ++i) f << (i ? " " : "") << v[i];
    f << "\n";
  }
  gzclose(in);
  f.close();
  ASSERT_GT(rewritten, 1000u);

  ds::CarmenLog a, b, c;
  ASSERT_EQ(ds::read_carmen_log(original, a), "");
  ASSERT_EQ(ds::read_carmen_log(path, b), "");
  ASSERT_EQ(ds::read_carmen_log(path, c, ds::ReadPolicy::kStrict, ds::kCarmenNoReturnRange), "");
  EXPECT_EQ(a.no_return.source, ds::NoReturnCode::Source::kCarmenDefault);
  EXPECT_EQ(b.no_return.source, ds::NoReturnCode::Source::kPeak) << b.no_return.describe();
  EXPECT_EQ(b.no_return.range, as_float(32.77));

  sextant::trajectory_eval::MapBuildOptions o;  // the localizer maps' settings: no-return ignored
  sextant::map_io::GridMap ma, mb, mc;
  ASSERT_EQ(sextant::trajectory_eval::build_map_from_scans(a.front_scans, o, ma), "");
  ASSERT_EQ(sextant::trajectory_eval::build_map_from_scans(b.front_scans, o, mb), "");
  ASSERT_EQ(sextant::trajectory_eval::build_map_from_scans(c.front_scans, o, mc), "");
  sextant::map_tools::GridComparison detected, carmen_rule;
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, mb, detected), "");
  ASSERT_EQ(sextant::map_tools::compare_grids(ma, mc, carmen_rule), "");
  std::printf(
      "csail-corrected vs rewritten with 32.77: agreement %.5f detected, %.5f with the 81.8 m "
      "rule\n",
      detected.agreement(), carmen_rule.agreement());
  EXPECT_GE(detected.agreement(), 0.999);
  EXPECT_LT(carmen_rule.agreement(), 0.99);
}

// The Radish corrected logs: the SICK logs keep CARMEN's 81.8 m (records unchanged);
// infinite-corridor's laser writes 51.01-51.16 m for no return.
TEST(CarmenNoReturn, RadishCorrectedLogs) {
  const std::string dir = std::string(SEXTANT_SHARED_DATA_DIR) + "/radish/";
  for (const char* name : {"intel-corrected.log.gz", "freiburg-079-corrected.log.gz",
                           "csail-corrected.log.gz", "infinite-corridor-corrected.log.gz"}) {
    SCOPED_TRACE(name);
    if (!fs::exists(dir + name)) GTEST_SKIP() << "missing " << dir + name;
    ds::CarmenLog log;
    ASSERT_EQ(ds::read_carmen_log(dir + name, log), "");
    const bool corridor = std::string(name).rfind("infinite", 0) == 0;
    EXPECT_EQ(log.no_return.source,
              corridor ? ds::NoReturnCode::Source::kPeak : ds::NoReturnCode::Source::kCarmenDefault)
        << log.no_return.describe();
    EXPECT_EQ(log.no_return.range, corridor ? as_float(51.01) : ds::kCarmenNoReturnRange);
  }
}
