// ParamTable and command-line parsing (io/params): precedence, every error message names its source
// and field, inclusive ranges, --help completeness, config-file round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sextant/io/params.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pio = sextant::io;

namespace {

struct Cfg {
  double ratio = 0.5;
  int beams = 180;
  std::int64_t seed = 42;
  bool verbose = false;
  std::string frame = "laser";
  std::string channel = "LASER_SCAN";
};

void bind(pio::ParamTable& t, Cfg& c) {
  t.add("ratio", "a ratio", &c.ratio, 0.0, 1.0);
  t.add("beams", "beam count", &c.beams, 1, 10000);
  t.add("seed", "random seed", &c.seed, 0, INT64_MAX);
  t.add("verbose", "print more", &c.verbose);
  t.add("frame", "sensor frame", &c.frame);
  t.add_channel("channel", "input channel", &c.channel);
}

std::string write_file(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  const std::string path = std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

pio::CommandLine parse(pio::ParamTable& t, std::vector<std::string> args) {
  args.insert(args.begin(), "prog");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return pio::parse_command_line(t, static_cast<int>(argv.size()), argv.data());
}

}  // namespace

TEST(Params, DefaultsComeFromTheStruct) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.find("ratio")->default_text, "0.5");
  EXPECT_EQ(t.find("beams")->default_text, "180");
  EXPECT_EQ(t.find("verbose")->default_text, "false");
  EXPECT_EQ(t.find("channel")->default_text, "LASER_SCAN");
  EXPECT_EQ(t.effective_line(),
            "ratio=0.5 beams=180 seed=42 verbose=false frame=laser channel=LASER_SCAN");
}

TEST(Params, FileThenCommandLineInOrder) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  const std::string path = write_file("precedence.conf",
                                      "# comment line\n"
                                      "ratio = 0.25   # trailing comment\n"
                                      "\n"
                                      "beams=360\n"
                                      "frame = \"laser # front\"\n"
                                      "verbose = yes\n");
  const auto cl = parse(t, {"--beams", "720", "--config", path, "--seed=7", "--beams=1440"});
  ASSERT_EQ(cl.error, "");
  EXPECT_EQ(cl.config_file, path);
  EXPECT_DOUBLE_EQ(c.ratio, 0.25);  // from the file
  EXPECT_EQ(c.beams, 1440);         // command line beats the file; the later override wins
  EXPECT_EQ(c.seed, 7);
  EXPECT_TRUE(c.verbose);
  EXPECT_EQ(c.frame, "laser # front");  // '#' inside quotes is not a comment
}

TEST(Params, BareBoolFlagAndSeparateValues) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  ASSERT_EQ(parse(t, {"--verbose", "--ratio", "+1", "--frame", "-x-"}).error, "");
  EXPECT_TRUE(c.verbose);
  EXPECT_DOUBLE_EQ(c.ratio, 1.0);
  EXPECT_EQ(c.frame, "-x-");
  ASSERT_EQ(parse(t, {"--verbose", "off"}).error, "");
  EXPECT_FALSE(c.verbose);
}

TEST(Params, FileErrorsNameFileLineAndField) {
  struct Case {
    std::string text;
    std::string expected_suffix;  // after "<path>:"
  };
  const std::vector<Case> cases = {
      {"ratio = 0.5\nratoi = 0.5\n", "2: unknown parameter 'ratoi'"},
      {"\n\nratio = abc\n", "3: parameter 'ratio': value 'abc' is not a number"},
      {"ratio = 5\n", "1: parameter 'ratio' = 5 is outside [0, 1]"},
      {"beams = 1.5\n", "1: parameter 'beams': value '1.5' is not an integer"},
      {"beams = 0\n", "1: parameter 'beams' = 0 is outside [1, 10000]"},
      {"beams = 99999999999999999999\n",
       "1: parameter 'beams' = 99999999999999999999 is outside [1, 10000]"},
      {"ratio = nan\n", "1: parameter 'ratio': value 'nan' is not a finite number"},
      {"ratio =\n", "1: parameter 'ratio': value '' is not a number"},
      {"verbose = maybe\n",
       "1: parameter 'verbose': value 'maybe' is not a bool (true/false, 1/0, yes/no, on/off)"},
      {"channel = A.B\n",
       "1: parameter 'channel': value 'A.B' is not a channel name (non-empty; letters, digits, "
       "'_', "
       "'-', '/', ':')"},
      {"frame = \"open\n", "1: parameter 'frame': unterminated quoted value"},
      {"just words\n", "1: expected 'key = value', got 'just words'"},
      {" = 3\n", "1: missing parameter name before '='"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Cfg c;
    pio::ParamTable t;
    bind(t, c);
    const std::string path = write_file("err" + std::to_string(i) + ".conf", cases[i].text);
    EXPECT_EQ(t.load_file(path), path + ":" + cases[i].expected_suffix) << cases[i].text;
    // Through the command line too: the config file's error is reported unchanged.
    EXPECT_EQ(parse(t, {"--config=" + path}).error, path + ":" + cases[i].expected_suffix);
  }
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.load_file("/nonexistent/x.conf"), "/nonexistent/x.conf: cannot open config file");
}

TEST(Params, ConfigFileIsARegularFileOfBoundedSize) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  // Devices, directories and FIFOs are refused before anything is read.
  EXPECT_EQ(t.load_file("/dev/zero"), "/dev/zero: config file is not a regular file");
  const std::string dir = write_file("dir_probe.conf", "");
  std::filesystem::remove(dir);
  std::filesystem::create_directories(dir);
  EXPECT_EQ(t.load_file(dir), dir + ": config file is not a regular file");
  EXPECT_EQ(parse(t, {"--config", dir}).error, dir + ": config file is not a regular file");
  // The size bound: exactly kMaxConfigFileBytes of comments is read, one byte more is not.
  const std::uint64_t max = pio::ParamTable::kMaxConfigFileBytes;
  std::string text = "ratio = 0.25\n#";
  text.append(max - text.size() - 1, 'x');
  text.push_back('\n');
  ASSERT_EQ(text.size(), max);
  EXPECT_EQ(t.load_file(write_file("max.conf", text)), "");
  EXPECT_EQ(c.ratio, 0.25);
  const std::string big = write_file("big.conf", text + "\n");
  EXPECT_EQ(t.load_file(big), big + ": config file larger than " + std::to_string(max) + " bytes");
}

TEST(Params, CommandLineErrorsNameTheField) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(parse(t, {"--nope=1"}).error, "command line: unknown option '--nope' (see --help)");
  EXPECT_EQ(parse(t, {"--nope", "1"}).error, "command line: unknown option '--nope' (see --help)");
  EXPECT_EQ(parse(t, {"--ratio=2"}).error, "command line: --ratio = 2 is outside [0, 1]");
  EXPECT_EQ(parse(t, {"--ratio", "x"}).error, "command line: --ratio: value 'x' is not a number");
  EXPECT_EQ(parse(t, {"--beams"}).error, "command line: --beams needs a value");
  // The flag is named as typed, in either spelling.
  double max_range = 10.0;
  t.add("max_range", "longest range [m]", &max_range, 0.1, 100.0);
  EXPECT_EQ(parse(t, {"--max-range=0"}).error,
            "command line: --max-range = 0 is outside [0.1, 100]");
  EXPECT_EQ(parse(t, {"--max_range=0"}).error,
            "command line: --max_range = 0 is outside [0.1, 100]");
  EXPECT_EQ(parse(t, {"stray"}).error,
            "command line: unexpected argument 'stray' (parameters are --key=value)");
  EXPECT_EQ(parse(t, {"--config"}).error, "command line: --config needs a file name");
  // --help wins over errors so that a user can always read it.
  EXPECT_TRUE(parse(t, {"--nope=1", "--help"}).help);
}

TEST(Params, FlagsAreKebabCaseAndConfigKeysSnakeCase) {
  struct {
    double max_range = 10.0;
    std::string scan_in = "LIDAR_FRONT";
  } c;
  pio::ParamTable t;
  t.add("max_range", "longest range [m]", &c.max_range, 0.1, 100.0);
  t.add_channel("scan-in", "scan channel", &c.scan_in);  // a kebab-case name is stored snake_case
  EXPECT_EQ(pio::flag_name("max_range"), "--max-range");
  ASSERT_NE(t.find("scan_in"), nullptr);
  EXPECT_EQ(t.find("scan_in"), t.find("scan-in"));
  EXPECT_EQ(parse(t, {"--max-range=20", "--scan-in", "A"}).error, "");
  EXPECT_EQ(c.max_range, 20.0);
  EXPECT_EQ(c.scan_in, "A");
  EXPECT_EQ(parse(t, {"--max_range", "30", "--scan_in=B"}).error, "");
  EXPECT_EQ(c.max_range, 30.0);
  EXPECT_EQ(c.scan_in, "B");
  EXPECT_EQ(t.load_text("max_range = 40\nscan-in = C\n", "x.conf"), "");
  EXPECT_EQ(c.max_range, 40.0);
  EXPECT_EQ(c.scan_in, "C");
  // --help shows the flag; the config file (and --print-config) the snake_case key.
  EXPECT_NE(t.help().find("--max-range=<number>   (config file: max_range)"), std::string::npos)
      << t.help();
  EXPECT_NE(t.help().find("--scan-in=<channel>"), std::string::npos);
  EXPECT_NE(t.config_text().find("\nscan_in = C\n"), std::string::npos) << t.config_text();
  EXPECT_THROW(t.add("max-range", "again", &c.max_range, 0.1, 100.0), std::invalid_argument);
}

TEST(Params, QuotedValuesKnowFiveEscapesAndRejectOthers) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.load_text("frame = \"a\\tb\\nc\\rd\\\"e\\\\f\"\n", "x.conf"), "");
  EXPECT_EQ(c.frame, "a\tb\nc\rd\"e\\f");
  EXPECT_EQ(
      t.load_text("frame = \"C:\\data\"\n", "x.conf"),
      "x.conf:1: parameter 'frame': unknown escape '\\d' in a quoted value (\\\" \\\\ \\n \\r \\t; "
      "write \\\\ for a backslash)");
  EXPECT_EQ(c.frame, "a\tb\nc\rd\"e\\f");  // unchanged
  // Control bytes have no text form: refused, so --print-config always reads back.
  EXPECT_EQ(t.set("frame", std::string("a\0b", 3), "x"),
            "x: parameter 'frame': value holds a control character (byte 0)");
  EXPECT_EQ(t.set("frame", "a\x1b[31m", "x"),
            "x: parameter 'frame': value holds a control character (byte 27)");
  // A file's error names the key as the file spells it.
  double max_range = 10.0;
  t.add("max_range", "longest range [m]", &max_range, 0.1, 100.0);
  EXPECT_EQ(t.load_text("max-range = 0\n", "y.conf"),
            "y.conf:1: parameter 'max-range' = 0 is outside [0.1, 100]");
}

TEST(Params, RangesAreInclusive) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.set("ratio", "0", "x"), "");
  EXPECT_EQ(t.set("ratio", "1", "x"), "");
  EXPECT_NE(t.set("ratio", "1.0000000000000002", "x"), "");  // nextafter(1, 2)
  EXPECT_NE(t.set("ratio", "-4.9e-324", "x"), "");           // the negative denormal below 0
  EXPECT_EQ(t.set("beams", "1", "x"), "");
  EXPECT_EQ(t.set("beams", "10000", "x"), "");
  EXPECT_EQ(t.set("beams", "10001", "x"), "x: parameter 'beams' = 10001 is outside [1, 10000]");
  EXPECT_EQ(c.beams, 10000);  // a rejected value leaves the field unchanged
  // 64-bit bounds are exact (not rounded through double).
  EXPECT_EQ(t.set("seed", "9223372036854775807", "x"), "");
  EXPECT_EQ(c.seed, INT64_MAX);
  EXPECT_EQ(t.set("seed", "9223372036854775808", "x"),
            "x: parameter 'seed' = 9223372036854775808 is outside [0, 9223372036854775807]");
  EXPECT_EQ(t.set("seed", "-1", "x"),
            "x: parameter 'seed' = -1 is outside [0, 9223372036854775807]");
}

TEST(Params, TableMisuseThrows) {
  Cfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_THROW(t.add("ratio", "again", &c.ratio, 0.0, 1.0), std::invalid_argument);
  double out_of_range = 3.0;
  EXPECT_THROW(t.add("bad_default", "x", &out_of_range, 0.0, 1.0), std::invalid_argument);
  EXPECT_EQ(t.find("bad_default"), nullptr);
  std::string bad_channel = "has space";
  EXPECT_THROW(t.add_channel("ch", "x", &bad_channel), std::invalid_argument);
}

TEST(Params, ConfigTextRoundTripsRandomValues) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::string alphabet = "ab #\"\\=x\n\r\tn";  // line breaks and tabs are escaped in quotes
  for (int trial = 0; trial < 200; ++trial) {
    Cfg a;
    pio::ParamTable ta;
    bind(ta, a);
    a.ratio = unit(rng);
    a.beams = 1 + static_cast<int>(rng() % 10000);
    a.seed = static_cast<std::int64_t>(rng() >> 1);
    a.verbose = (rng() & 1) != 0;
    a.frame.clear();
    for (std::size_t k = rng() % 6; k > 0; --k) a.frame += alphabet[rng() % alphabet.size()];
    Cfg b;
    b.frame = "other";
    pio::ParamTable tb;
    bind(tb, b);
    ASSERT_EQ(tb.load_text(ta.config_text(), "roundtrip"), "") << ta.config_text();
    EXPECT_EQ(b.ratio, a.ratio);  // shortest round-trip formatting is exact
    EXPECT_EQ(b.beams, a.beams);
    EXPECT_EQ(b.seed, a.seed);
    EXPECT_EQ(b.verbose, a.verbose);
    EXPECT_EQ(b.frame, a.frame) << ta.config_text();
    EXPECT_EQ(tb.effective_line(), ta.effective_line());
  }
}

namespace {
enum class Method { kPoint, kPlane };
struct ToolCfg {
  std::string target, source, out = "out.txt";
  Method method = Method::kPoint;
  std::size_t points = 1000;
  double alphas[4] = {0.1, 0.2, 0.3, 0.4};
  std::string status_out;  // optional channel: off
};
void bind(pio::ParamTable& t, ToolCfg& c) {
  t.add_positional("target", "target cloud", &c.target);
  t.add_positional("source", "source cloud", &c.source);
  t.add_positional("out", "output file", &c.out, false);
  t.add_choice("method", "point or plane", &c.method,
               {{"point", Method::kPoint}, {"plane", Method::kPlane}});
  t.add("points", "point budget", &c.points, std::size_t{1}, std::size_t{1} << 40);
  t.add_list("alphas", "noise", c.alphas, 4, 0.0, 1.0);
  t.add_optional_channel("status_out", "status channel or \"\"", &c.status_out);
}
}  // namespace

TEST(Params, PositionalArgumentsFillInOrderAndRequiredOnesMustBeGiven) {
  ToolCfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.positional_usage(), "<target> <source> [<out>]");
  auto cl = parse(t, {"a.pcd", "--points", "7", "b.pcd"});
  ASSERT_EQ(cl.error, "");
  EXPECT_EQ(c.target, "a.pcd");
  EXPECT_EQ(c.source, "b.pcd");
  EXPECT_EQ(c.out, "out.txt");  // optional, not given: its default
  EXPECT_EQ(c.points, 7u);
  // The flag spelling sets a positional too, and bare arguments then fill the others.
  ToolCfg d;
  pio::ParamTable td;
  bind(td, d);
  EXPECT_EQ(parse(td, {"y", "--target=x"}).error, "");
  EXPECT_EQ(d.target, "x");
  EXPECT_EQ(d.source, "y");
  // "-x" is a mistyped option; "-" and numbers are values; after "--" everything is a value.
  ToolCfg g;
  pio::ParamTable tg;
  bind(tg, g);
  EXPECT_EQ(parse(tg, {"-v", "a", "b"}).error, "command line: unknown option '-v' (see --help)");
  ASSERT_EQ(parse(tg, {"-", "-5", "--", "--odd-name"}).error, "");
  EXPECT_EQ(g.target, "-");
  EXPECT_EQ(g.source, "-5");
  EXPECT_EQ(g.out, "--odd-name");
  ToolCfg e;
  pio::ParamTable te;
  bind(te, e);
  EXPECT_EQ(parse(te, {"a", "b", "c", "d"}).error,
            "command line: unexpected argument 'd' (parameters are --key=value; every positional "
            "argument is already given)");
  ToolCfg f;
  pio::ParamTable tf;
  bind(tf, f);
  EXPECT_EQ(parse(tf, {"--points=3"}).error, "command line: missing <target> (see --help)");
  EXPECT_TRUE(parse(tf, {"--help"}).help);        // --help never fails for a missing positional
  const auto pc = parse(tf, {"--print-config"});  // nor does --print-config
  EXPECT_TRUE(pc.print_config);
  EXPECT_EQ(pc.error, "");
  const std::string help = tf.help();
  EXPECT_NE(help.find("<target>, --target=<string>"), std::string::npos) << help;
  EXPECT_NE(help.find("(required)"), std::string::npos) << help;
}

TEST(Params, ChoicesListsSizesAndOptionalChannelsAreChecked) {
  ToolCfg c;
  pio::ParamTable t;
  bind(t, c);
  EXPECT_EQ(t.find("method")->default_text, "point");
  EXPECT_EQ(t.find("alphas")->default_text, "0.1,0.2,0.3,0.4");
  EXPECT_EQ(t.find("status_out")->default_text, "\"\"");
  ASSERT_EQ(parse(t, {"a", "b", "--method", "plane", "--alphas=0,+0.5, 1,0.25",
                      "--status-out=SEXTANT_STATUS", "--points=1099511627776"})
                .error,
            "");
  EXPECT_EQ(c.method, Method::kPlane);
  EXPECT_EQ(c.alphas[0], 0.0);
  EXPECT_EQ(c.alphas[1], 0.5);
  EXPECT_EQ(c.alphas[2], 1.0);
  EXPECT_EQ(c.alphas[3], 0.25);
  EXPECT_EQ(c.status_out, "SEXTANT_STATUS");
  EXPECT_EQ(c.points, std::size_t{1} << 40);
  EXPECT_EQ(t.value_text("method"), "plane");
  EXPECT_EQ(t.value_text("alphas"), "0,0.5,1,0.25");
  // Errors name the flag as typed and what it accepts; a bad list changes no value.
  const std::pair<std::vector<std::string>, std::string> bad[] = {
      {{"--method=line"}, "command line: --method: value 'line' is not one of point|plane"},
      {{"--alphas=0.1,0.2,0.3"},
       "command line: --alphas: value '0.1,0.2,0.3' has 3 numbers, expected 4"},
      {{"--alphas=0.1,0.2,0.3,2"}, "command line: --alphas = 0.1,0.2,0.3,2: 2 is outside [0, 1]"},
      {{"--alphas=0.1,,0.3,0.4"},
       "command line: --alphas: value '0.1,,0.3,0.4' is not 4 comma-separated finite numbers"},
      {{"--alphas=0.1,nan,0.3,0.4"},
       "command line: --alphas: value '0.1,nan,0.3,0.4' is not 4 comma-separated finite numbers"},
      {{"--points=0"}, "command line: --points = 0 is outside [1, 1099511627776]"},
      {{"--points=-1"}, "command line: --points = -1 is outside [1, 1099511627776]"},
      {{"--status-out=has space"},
       "command line: --status-out: value 'has space' is not a channel name (\"\" for off, or "
       "letters, digits, '_', '-', '/', ':')"},
  };
  for (const auto& [args, want] : bad) {
    std::vector<std::string> full = {"a", "b"};
    full.insert(full.end(), args.begin(), args.end());
    EXPECT_EQ(parse(t, full).error, want) << args[0];
  }
  EXPECT_EQ(t.value_text("alphas"), "0,0.5,1,0.25");
  ASSERT_EQ(parse(t, {"a", "b", "--status-out="}).error, "");  // "" turns it off
  EXPECT_EQ(c.status_out, "");
  // The config file takes the same forms and round-trips through config_text().
  ToolCfg d;
  pio::ParamTable td;
  bind(td, d);
  ASSERT_EQ(td.load_text(t.config_text(), "roundtrip"), "") << t.config_text();
  EXPECT_EQ(td.effective_line(), t.effective_line());
  EXPECT_EQ(d.method, Method::kPlane);
}

TEST(Params, NewTypesRefuseBadDefinitions) {
  pio::ParamTable t;
  Method m = static_cast<Method>(7);  // none of the listed values
  EXPECT_THROW(t.add_choice("m", "x", &m, {{"point", Method::kPoint}}), std::invalid_argument);
  double v[2] = {0.5, 2.0};
  EXPECT_THROW(t.add_list("v", "x", v, 2, 0.0, 1.0), std::invalid_argument);  // 2 outside
  EXPECT_THROW(t.add_list("w", "x", v, 0, 0.0, 1.0), std::invalid_argument);
  std::size_t n = 5;
  EXPECT_THROW(t.add("n", "x", &n, std::size_t{1}, SIZE_MAX), std::invalid_argument);
  std::string ch = "bad channel";
  EXPECT_THROW(t.add_optional_channel("c", "x", &ch), std::invalid_argument);
  Method p = Method::kPoint;
  EXPECT_THROW(t.add_choice("p", "x", &p, {{"point", Method::kPoint}, {"point", Method::kPlane}}),
               std::invalid_argument);  // a word twice
  EXPECT_THROW(t.add_choice("q", "x", &p, {{"a b", Method::kPoint}}), std::invalid_argument);
  double d = 0.5;
  EXPECT_THROW(t.add("d", "x", &d, 1.0, 0.0), std::invalid_argument);  // min > max
  EXPECT_THROW(t.add("m", "x", &n, std::size_t{9}, std::size_t{3}), std::invalid_argument);
  EXPECT_TRUE(t.entries().empty());
}

TEST(Params, RepeatedValuesAppendAndAPositionalListTakesTheRest) {
  struct Cfg2 {
    std::string out;
    std::vector<std::string> logs, ignore;
  } c;
  pio::ParamTable t;
  t.add_positional("out", "output", &c.out);
  t.add_positional_list("logs", "input logs", &c.logs, 1);
  t.add_repeated("ignore", "channel to ignore", &c.ignore);
  EXPECT_EQ(t.positional_usage(), "<out> <logs>...");
  ASSERT_EQ(parse(t, {"o.txt", "a.log", "--ignore", "X", "b.log", "--ignore=Y Z", "c.log"}).error,
            "");
  EXPECT_EQ(c.out, "o.txt");
  EXPECT_EQ(c.logs, (std::vector<std::string>{"a.log", "b.log", "c.log"}));
  EXPECT_EQ(c.ignore, (std::vector<std::string>{"X", "Y Z"}));
  EXPECT_EQ(t.value_text("ignore"), "X,\"Y Z\"");
  // The config file holds one line per element and reads back to the same list.
  struct Cfg2 d;
  pio::ParamTable td;
  td.add_positional("out", "output", &d.out);
  td.add_positional_list("logs", "input logs", &d.logs, 1);
  td.add_repeated("ignore", "channel to ignore", &d.ignore);
  ASSERT_EQ(td.load_text(t.config_text(), "roundtrip"), "") << t.config_text();
  EXPECT_EQ(d.ignore, c.ignore);
  EXPECT_EQ(d.logs, c.logs);
  // Too few list elements, and a list that does not start empty.
  struct Cfg2 e;
  pio::ParamTable te;
  te.add_positional("out", "output", &e.out);
  te.add_positional_list("logs", "input logs", &e.logs, 1);
  EXPECT_EQ(parse(te, {"o.txt"}).error, "command line: missing <logs> (at least 1) (see --help)");
  std::vector<std::string> not_empty = {"x"};
  EXPECT_THROW(te.add_repeated("r", "x", &not_empty), std::invalid_argument);
  std::vector<std::string> second;
  EXPECT_THROW(te.add_positional_list("more", "x", &second, 0), std::invalid_argument);
  std::string late;
  EXPECT_THROW(te.add_positional("late", "x", &late), std::invalid_argument);
  EXPECT_NE(te.help().find("(at least 1)"), std::string::npos) << te.help();
}
