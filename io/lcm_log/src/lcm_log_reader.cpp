#include "sextant/io/lcm_log_reader.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace sextant::io {
namespace {

std::uint64_t be64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

}  // namespace

LcmLogReader::~LcmLogReader() { close(); }

void LcmLogReader::close() noexcept {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

std::string LcmLogReader::open(const std::string& path) {
  close();
  path_ = path;
  error_.clear();
  size_ = pos_ = good_end_ = unreported_ = events_ = corrupt_ = 0;
  resyncing_ = false;
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) return path + ": cannot open: " + std::strerror(errno);
  struct stat st {};
  if (fstat(fileno(file_), &st) != 0 || !S_ISREG(st.st_mode)) {
    close();
    return path + ": not a regular file";
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  return {};
}

LcmLogStatus LcmLogReader::report(std::uint64_t offset, const std::string& what) {
  ++corrupt_;
  error_ = path_ + ": truncated or corrupt event at byte " + std::to_string(offset) + ": " + what;
  return LcmLogStatus::kCorrupt;
}

LcmLogStatus LcmLogReader::corrupt(std::uint64_t offset, const std::string& what) {
  // The bytes up to the next sync word belong to this report; the search for it resumes one
  // byte after this event's sync word.
  resyncing_ = true;
  seek(offset + 1);
  return report(offset, what);
}

void LcmLogReader::seek(std::uint64_t offset) {
  pos_ = offset;
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) close();
}

LcmLogStatus LcmLogReader::next(LcmLogEvent& ev) {
  if (file_ == nullptr) return LcmLogStatus::kEnd;
  // Find the sync word, byte by byte (liblcm's lcm_eventlog_read_next_event does the same).
  std::uint32_t word = 0;
  for (;;) {
    const int c = pos_ < size_ ? getc(file_) : EOF;
    if (c == EOF) {
      close();
      // Bytes after the last complete event that hold no event: a truncated or garbled tail.
      if (!resyncing_ && pos_ > unreported_) {
        return report(unreported_, std::to_string(size_ - unreported_) +
                                       " bytes up to the end of the file (" +
                                       std::to_string(size_) + " bytes) hold no complete event");
      }
      return LcmLogStatus::kEnd;
    }
    ++pos_;
    word = (word << 8) | static_cast<std::uint32_t>(c);
    if (word == kSyncWord) break;
  }
  const std::uint64_t offset = pos_ - 4;
  if (!resyncing_ && offset > unreported_) {
    // Bytes between two events that are not an event: reported on their own, then the event
    // at `offset` is read by the next call.
    const std::uint64_t from = unreported_;
    unreported_ = offset;
    seek(offset);
    return report(from, std::to_string(offset - from) + " bytes before the next event (at byte " +
                            std::to_string(offset) + ") are not an event");
  }
  resyncing_ = false;
  unreported_ = offset;
  ev.offset = offset;
  ev.skipped = offset - good_end_;

  unsigned char h[kHeaderBytes - 4];
  // The size is the one at open(): a file still being written is read up to that size only, so
  // no length is trusted beyond bytes known to exist (pos_ can pass size_ while searching).
  const std::uint64_t left_after_sync = pos_ < size_ ? size_ - pos_ : 0;
  if (left_after_sync < sizeof h || std::fread(h, 1, sizeof h, file_) != sizeof h) {
    return corrupt(offset, "header needs " + std::to_string(kHeaderBytes) + " bytes, " +
                               std::to_string(left_after_sync + 4) + " left in the file");
  }
  pos_ += sizeof h;
  const auto channel_len = static_cast<std::int32_t>(be32(h + 16));
  const auto data_len = static_cast<std::int32_t>(be32(h + 20));
  if (channel_len < 1 || channel_len > kMaxChannelLength) {
    return corrupt(offset, "channel length " + std::to_string(channel_len) + " outside [1, " +
                               std::to_string(kMaxChannelLength) + "]");
  }
  if (data_len < 0) return corrupt(offset, "negative data length " + std::to_string(data_len));
  const std::uint64_t left = pos_ < size_ ? size_ - pos_ : 0;
  const std::uint64_t body =
      static_cast<std::uint64_t>(channel_len) + static_cast<std::uint64_t>(data_len);
  if (body > left) {
    return corrupt(offset, "channel length " + std::to_string(channel_len) + " + data length " +
                               std::to_string(data_len) + " exceed the " + std::to_string(left) +
                               " bytes left in the file");
  }
  // Bounded by the file size above: these resizes cannot be asked for more than the file holds.
  ev.channel.resize(static_cast<std::size_t>(channel_len));
  ev.data.resize(static_cast<std::size_t>(data_len));
  if (std::fread(ev.channel.data(), 1, ev.channel.size(), file_) != ev.channel.size() ||
      (data_len > 0 && std::fread(ev.data.data(), 1, ev.data.size(), file_) != ev.data.size())) {
    return corrupt(offset, "file ended inside the event (it shrank while being read)");
  }
  pos_ += body;
  ev.eventnum = static_cast<std::int64_t>(be64(h));
  ev.timestamp = static_cast<std::int64_t>(be64(h + 8));
  good_end_ = unreported_ = pos_;
  ++events_;
  return LcmLogStatus::kEvent;
}

}  // namespace sextant::io
