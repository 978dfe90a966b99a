#pragma once
// sextant::io::LcmLogReader: reads LCM event logs (what lcm-logger and lcm::LogFile write)
// without liblcm, so that no length field can make a reader allocate or read past the file.
//
// Format (LCM's "log file format", all integers big-endian), per event:
//   uint32 sync word 0xEDA1DA01 | int64 event number | int64 timestamp [us] |
//   int32 channel length | int32 data length | channel bytes | data bytes
//
// Errors: every byte of the file is either part of a complete event or reported, once, by a
// kCorrupt from next() (error() names the file and the byte offset):
//  * a corrupt event: channel length outside [1, kMaxChannelLength] (liblcm's bound), negative
//    data length, or channel + data longer than the bytes left in the file (so a length field
//    can never make the reader allocate more than the file holds);
//  * bytes between two events that are not an event (garbage);
//  * bytes after the last complete event that hold none (a truncated tail).
// Resynchronisation: next() then goes on with the next sync word, searched byte by byte as
// liblcm's lcm_eventlog_read_next_event() does (after a corrupt event, from one byte after its
// sync word; the bytes skipped on the way belong to that one report). liblcm 1.3 itself stops
// reading at the first event that is not followed by a sync word or the end of the file.
//
// Buffers: the caller owns the LcmLogEvent; next() reuses its channel and data capacity, so once
// they have grown to the largest event, reading allocates nothing.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace sextant::io {

struct LcmLogEvent {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;  // [us] as written by the logger
  std::string channel;
  std::vector<std::uint8_t> data;  // payload, data.size() bytes
  std::uint64_t offset = 0;        // [bytes] file offset of the event's sync word
  std::uint64_t skipped = 0;       // [bytes] since the end of the previous event (reported)
};

enum class LcmLogStatus {
  kEvent,    // `ev` holds the next complete event
  kEnd,      // end of file (or not open)
  kCorrupt,  // a corrupt or truncated event; error() says where; call next() again to go on
};

class LcmLogReader {
 public:
  static constexpr std::uint32_t kSyncWord = 0xEDA1DA01u;
  static constexpr std::uint64_t kHeaderBytes = 28;  // sync 4 + eventnum 8 + time 8 + 4 + 4
  static constexpr std::int32_t kMaxChannelLength = 999;

  LcmLogReader() = default;
  ~LcmLogReader();
  LcmLogReader(const LcmLogReader&) = delete;
  LcmLogReader& operator=(const LcmLogReader&) = delete;

  // Opens `path`, which must be a regular file. Returns "" or an error naming the file.
  [[nodiscard]] std::string open(const std::string& path);
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return file_ != nullptr; }

  // Reads the next event into `ev` (on kCorrupt, ev.offset is the corrupt event's offset and
  // the rest of `ev` is unspecified).
  [[nodiscard]] LcmLogStatus next(LcmLogEvent& ev);

  // After kCorrupt: "<path>: truncated or corrupt event at byte <offset>: <what>".
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::uint64_t size() const noexcept { return size_; }  // [bytes] at open()
  // [bytes] offset just past the last complete event returned (0 before the first).
  [[nodiscard]] std::uint64_t good_end() const noexcept { return good_end_; }
  [[nodiscard]] std::uint64_t events() const noexcept { return events_; }
  [[nodiscard]] std::uint64_t corrupt_events() const noexcept { return corrupt_; }

 private:
  LcmLogStatus report(std::uint64_t offset, const std::string& what);
  LcmLogStatus corrupt(std::uint64_t offset, const std::string& what);
  void seek(std::uint64_t offset);

  std::FILE* file_ = nullptr;
  std::string path_;
  std::string error_;
  std::uint64_t size_ = 0;
  std::uint64_t pos_ = 0;       // [bytes] current read offset
  std::uint64_t good_end_ = 0;  // [bytes] end of the last complete event
  std::uint64_t events_ = 0;
  std::uint64_t corrupt_ = 0;
  std::uint64_t unreported_ = 0;  // [bytes] first byte neither in an event nor reported
  bool resyncing_ = false;        // after a corrupt event: skipped bytes belong to its report
};

}  // namespace sextant::io
