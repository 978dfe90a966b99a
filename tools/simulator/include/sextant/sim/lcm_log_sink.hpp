#pragma once
// An EventSink writing a standard LCM event log (lcm::LogFile, readable by lcm-logplayer).
// The log is written to "<path>.partial" and renamed onto <path> by finish(), after an fsync,
// so an interrupted run never leaves a truncated log under the requested name.
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>

#include "sextant/sim/simulation.hpp"

namespace sextant::sim {

class LcmLogSink final : public EventSink {
 public:
  explicit LcmLogSink(std::string path);
  ~LcmLogSink() override;  // removes the partial file unless finish() succeeded

  // "" when the temporary log is open, else an error naming the file.
  [[nodiscard]] const std::string& open_error() const noexcept { return open_error_; }
  std::string write(std::int64_t utime, const std::string& channel,
                    const std::vector<std::uint8_t>& payload) override;
  // Flushes, fsyncs, closes and renames. "" or an error naming the file.
  [[nodiscard]] std::string finish();

 private:
  std::string path_, tmp_path_, open_error_;
  std::unique_ptr<lcm::LogFile> log_;
  std::vector<std::uint8_t> scratch_;
  bool finished_ = false;
};

}  // namespace sextant::sim
