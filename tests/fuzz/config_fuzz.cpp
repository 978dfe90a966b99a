// Config files (io/params: ParamTable::load_text, what --config FILE parses) on a
// table with one entry of every parameter type.
// Checks: an error names the origin; after a successful load every number lies in its range,
// the channel is a valid channel name, and the config the table prints (--print-config's
// config_text()) loads into a fresh table to the same values.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "sextant/io/params.hpp"

namespace {

struct Config {
  double resolution = 0.05;
  int beams = 360;
  std::int64_t stamp = 0;
  bool enabled = false;
  std::string frame = "laser";
  std::string channel = "LIDAR_FRONT";
  std::size_t capacity = 64;
  std::string status_out;  // optional channel
  enum class Mode { kFast, kExact } mode = Mode::kExact;
  double alphas[3] = {0.1, 0.2, 0.3};
  std::vector<std::string> ignore;  // repeatable
};

void bind(sextant::io::ParamTable& t, Config& c) {
  t.add("resolution", "[m] a double", &c.resolution, 0.01, 1.0);
  t.add("beams", "an int", &c.beams, 1, 100000);
  t.add("stamp", "[us] an int64", &c.stamp, INT64_MIN, INT64_MAX);
  t.add("enabled", "a bool", &c.enabled);
  t.add("frame", "a free string", &c.frame);
  t.add_channel("channel", "a channel", &c.channel);
  t.add("capacity", "a size_t", &c.capacity, std::size_t{1}, std::size_t{1} << 40);
  t.add_optional_channel("status_out", "an optional channel", &c.status_out);
  t.add_choice("mode", "a choice", &c.mode,
               {{"fast", Config::Mode::kFast}, {"exact", Config::Mode::kExact}});
  t.add_list("alphas", "a list of 3", c.alphas, 3, 0.0, 1.0);
  t.add_repeated("ignore", "a repeatable string", &c.ignore);
}

bool valid_channel(std::string_view s) {
  if (s.empty()) return false;
  for (char ch : s) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '/' || ch == ':';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Config c;
  sextant::io::ParamTable table;
  bind(table, c);
  const std::string err = table.load_text(text, "fuzz.conf");
  if (!err.empty()) {
    SEXTANT_FUZZ_CHECK(err.rfind("fuzz.conf:", 0) == 0, "error does not name the file: " + err);
    return 0;
  }
  SEXTANT_FUZZ_CHECK(c.resolution >= 0.01 && c.resolution <= 1.0, "resolution out of range");
  SEXTANT_FUZZ_CHECK(c.beams >= 1 && c.beams <= 100000, "beams out of range");
  SEXTANT_FUZZ_CHECK(valid_channel(c.channel), "invalid channel '" + c.channel + "'");
  SEXTANT_FUZZ_CHECK(c.status_out.empty() || valid_channel(c.status_out), "invalid status_out");
  SEXTANT_FUZZ_CHECK(c.capacity >= 1 && c.capacity <= (std::size_t{1} << 40), "capacity range");
  for (double a : c.alphas) SEXTANT_FUZZ_CHECK(a >= 0.0 && a <= 1.0, "alphas out of range");

  const std::string printed = table.config_text();
  Config d;
  sextant::io::ParamTable again;
  bind(again, d);
  const std::string rerr = again.load_text(printed, "printed.conf");
  SEXTANT_FUZZ_CHECK(rerr.empty(), "the printed config does not load: " + rerr);
  SEXTANT_FUZZ_CHECK(
      d.resolution == c.resolution && d.beams == c.beams && d.stamp == c.stamp &&
          d.enabled == c.enabled && d.frame == c.frame && d.channel == c.channel &&
          d.capacity == c.capacity && d.status_out == c.status_out && d.mode == c.mode &&
          d.alphas[0] == c.alphas[0] && d.alphas[1] == c.alphas[1] && d.alphas[2] == c.alphas[2] &&
          d.ignore == c.ignore,
      "the printed config loads to other values (frame '" + c.frame + "' -> '" + d.frame + "')");
  return 0;
}
