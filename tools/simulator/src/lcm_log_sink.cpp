#include "sextant/sim/lcm_log_sink.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace sextant::sim {

LcmLogSink::LcmLogSink(std::string path) : path_(std::move(path)), tmp_path_(path_ + ".partial") {
  log_ = std::make_unique<lcm::LogFile>(tmp_path_, "w");
  if (!log_->good()) {
    open_error_ = path_ + ": cannot create " + tmp_path_ + ": " + std::strerror(errno);
    log_.reset();
  }
}

LcmLogSink::~LcmLogSink() {
  if (!finished_) {
    log_.reset();
    std::remove(tmp_path_.c_str());
  }
}

std::string LcmLogSink::write(std::int64_t utime, const std::string& channel,
                              const std::vector<std::uint8_t>& payload) {
  if (!log_) return open_error_.empty() ? path_ + ": log already closed" : open_error_;
  scratch_.assign(payload.begin(), payload.end());  // LogEvent wants a mutable pointer
  lcm::LogEvent ev;
  ev.eventnum = 0;  // assigned by LCM
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(scratch_.size());
  ev.data = scratch_.data();
  if (log_->writeEvent(&ev) != 0) return path_ + ": write failed: " + std::strerror(errno);
  return "";
}

std::string LcmLogSink::finish() {
  if (!log_) return open_error_.empty() ? path_ + ": log already closed" : open_error_;
  FILE* f = log_->getFilePtr();
  if (std::fflush(f) != 0 || ::fsync(fileno(f)) != 0)
    return path_ + ": flush failed: " + std::strerror(errno);
  log_.reset();
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0)
    return path_ + ": rename from " + tmp_path_ + " failed: " + std::strerror(errno);
  finished_ = true;
  return "";
}

}  // namespace sextant::sim
