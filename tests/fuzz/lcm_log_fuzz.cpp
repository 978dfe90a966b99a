// The LCM event-log reader (io/lcm_log) on arbitrary file contents.
// Checks, against the input bytes themselves:
//  * every event returned lies inside the file, starts with the sync word, and its channel and
//    data are the file's bytes at the header's lengths; events come in increasing offsets;
//  * next() ends (at most one call per byte plus one) and good_end() never passes the size;
//  * a file read without any kCorrupt is exactly a sequence of events (every byte is either in
//    an event or reported).
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_support.hpp"
#include "sextant/io/lcm_log_reader.hpp"

namespace {
std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using sextant::io::LcmLogReader;
  using sextant::io::LcmLogStatus;
  const std::string path = sextant::fuzz::write_scratch("fuzz.lcmlog", data, size);
  LcmLogReader reader;
  const std::string err = reader.open(path);
  SEXTANT_FUZZ_CHECK(err.empty(), err);
  SEXTANT_FUZZ_CHECK(reader.size() == size, "size() is not the file size");

  sextant::io::LcmLogEvent ev;
  std::uint64_t calls = 0, corrupt = 0, events = 0, expected_offset = 0, last_end = 0;
  bool tiled = true;
  for (;;) {
    SEXTANT_FUZZ_CHECK(++calls <= size + 2, "next() does not reach the end");
    const LcmLogStatus st = reader.next(ev);
    if (st == LcmLogStatus::kEnd) break;
    if (st == LcmLogStatus::kCorrupt) {
      ++corrupt;
      SEXTANT_FUZZ_CHECK(!reader.error().empty(), "kCorrupt without an error()");
      continue;
    }
    ++events;
    const std::uint64_t off = ev.offset;
    const std::uint64_t end = off + LcmLogReader::kHeaderBytes + ev.channel.size() + ev.data.size();
    SEXTANT_FUZZ_CHECK(end <= size, "an event reaches past the end of the file");
    SEXTANT_FUZZ_CHECK(events == 1 || off >= last_end, "events overlap or go backwards");
    SEXTANT_FUZZ_CHECK(be32(data + off) == LcmLogReader::kSyncWord, "event without its sync word");
    SEXTANT_FUZZ_CHECK(
        be32(data + off + 20) == ev.channel.size() && be32(data + off + 24) == ev.data.size(),
        "lengths differ from the header");
    SEXTANT_FUZZ_CHECK(
        !ev.channel.empty() && int(ev.channel.size()) <= LcmLogReader::kMaxChannelLength,
        "channel length outside [1, kMaxChannelLength]");
    SEXTANT_FUZZ_CHECK(std::memcmp(ev.channel.data(), data + off + 28, ev.channel.size()) == 0,
                       "channel bytes differ from the file");
    SEXTANT_FUZZ_CHECK(
        ev.data.empty() ||
            std::memcmp(ev.data.data(), data + off + 28 + ev.channel.size(), ev.data.size()) == 0,
        "data bytes differ from the file");
    SEXTANT_FUZZ_CHECK(reader.good_end() == end, "good_end() is not the end of the last event");
    if (off != expected_offset) tiled = false;
    expected_offset = last_end = end;
  }
  SEXTANT_FUZZ_CHECK(reader.good_end() <= size, "good_end() past the file size");
  SEXTANT_FUZZ_CHECK(reader.events() == events, "events() miscounts");
  if (corrupt == 0)
    SEXTANT_FUZZ_CHECK(tiled && expected_offset == size, "bytes neither in an event nor reported");
  return 0;
}
