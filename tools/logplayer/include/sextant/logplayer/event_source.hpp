#pragma once
// Where events come from: a CARMEN log, an LCM event log, or an image folder, in time order.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "sextant/datasets/read_policy.hpp"
#include "sextant/logplayer/carmen_to_lcm.hpp"
#include "sextant/logplayer/event.hpp"

namespace sextant::logplayer {

enum class InputKind { kCarmen, kLcmLog, kImageFolder };

struct SourceOptions {
  datasets::ReadPolicy policy = datasets::ReadPolicy::kStrict;
  CarmenConversion carmen;
  bool image_raw_rgb = false;  // decode PNG/JPEG to RGB8 (OpenCV) instead of passing bytes through
  std::string camera_frame = "camera";
  // Events are released in utime order through a window this long of log time. CARMEN logs
  // interleave processes: intel's ipc times go back by up to 0.9 s in file order, so 2 s covers
  // them; an event older than the window is released late and counted in out_of_order().
  double reorder_window_s = 2.0;
  // CARMEN logs whose microseconds lost their leading zeros (intel.clf; the signature and the
  // rule are in datasets/stamp_repair.hpp) get their stamps repaired from a first pass over the
  // file. Logs without the signature (fr079.clf, every simulator log) are left bit-identical.
  bool repair_carmen_stamps = true;
  // CARMEN: the range the laser writes for "no return" (--no-return-range) [m]. nullopt: detected
  // from a first pass over the log (datasets::NoReturnDetector). A code other than CARMEN's
  // default 81.8 m is written into every scan's range_max.
  std::optional<double> no_return_range;
};

class EventSource {
 public:
  virtual ~EventSource() = default;
  // Next event in time order; false at the end or on error (error() != "").
  [[nodiscard]] virtual bool next(Event& ev) = 0;
  [[nodiscard]] virtual std::string error() const = 0;
  // Messages released later than a newer one (beyond the reorder window).
  [[nodiscard]] virtual std::size_t out_of_order() const = 0;
  // Lines/events skipped in lenient mode.
  [[nodiscard]] virtual std::size_t skipped() const = 0;
  // Stamps changed by the CARMEN stamp repair (0 for other sources or logs without the defect).
  [[nodiscard]] virtual std::size_t stamps_repaired() const { return 0; }
  // What the source did to the input beyond reading it, for the user ("" = nothing): an image
  // folder whose time file is shorter than its frames (datasets/image_folder.hpp).
  [[nodiscard]] virtual std::string notice() const { return ""; }
  // CARMEN: the no-return code used, one line (NoReturnCode::describe); "" for other sources.
  [[nodiscard]] virtual std::string no_return() const { return {}; }
};

// Directory -> image folder; file starting with the LCM log magic -> LCM log; else CARMEN.
[[nodiscard]] InputKind detect_input(const std::string& path);

// Opens `path`. Returns nullptr and sets `error` ("file[:line]: what") when it cannot be read.
[[nodiscard]] std::unique_ptr<EventSource> open_event_source(const std::string& path,
                                                             const SourceOptions& options,
                                                             std::string& error);

}  // namespace sextant::logplayer
