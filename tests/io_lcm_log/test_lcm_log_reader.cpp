// sextant::io::LcmLogReader against liblcm: logs written by lcm_eventlog_write_event() read back
// byte for byte; truncation at every byte offset; hostile length fields; garbage between events
// (liblcm's reader is the oracle for the logs it reads without crashing).
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sextant/allocation_counter/allocation_counter.hpp>
#include <string>
#include <vector>

#include "sextant/io/lcm_log_reader.hpp"

namespace {

using sextant::io::LcmLogEvent;
using sextant::io::LcmLogReader;
using sextant::io::LcmLogStatus;

struct Ev {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
  bool operator==(const Ev&) const = default;
};

std::string out_path(const std::string& name) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

// n events with seeded channels (1..40 characters), payloads (0..max_data bytes) and stamps
// (including negative and INT64 extremes, which the format carries unchanged).
std::vector<Ev> make_events(int n, std::uint64_t seed, int max_data = 300) {
  std::mt19937_64 rng(seed);
  std::vector<Ev> out;
  for (int i = 0; i < n; ++i) {
    Ev e;
    e.timestamp = static_cast<std::int64_t>(rng());
    if (i == 1) e.timestamp = INT64_MAX;
    if (i == 2) e.timestamp = INT64_MIN;
    const int clen = 1 + static_cast<int>(rng() % 40);
    for (int k = 0; k < clen; ++k) e.channel.push_back(static_cast<char>('A' + rng() % 26));
    e.data.resize(static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(max_data + 1)));
    for (auto& b : e.data) b = static_cast<std::uint8_t>(rng());
    out.push_back(std::move(e));
  }
  return out;
}

void write_liblcm(const std::string& path, std::vector<Ev>& events) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (Ev& e : events) {
    lcm_eventlog_event_t le{};
    le.timestamp = e.timestamp;
    le.channellen = static_cast<std::int32_t>(e.channel.size());
    le.datalen = static_cast<std::int32_t>(e.data.size());
    le.channel = e.channel.data();
    le.data = e.data.data();
    ASSERT_EQ(lcm_eventlog_write_event(log, &le), 0);
    e.eventnum = le.eventnum;
  }
  lcm_eventlog_destroy(log);
}

std::vector<Ev> read_liblcm(const std::string& path) {
  std::vector<Ev> out;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) return out;
  while (lcm_eventlog_event_t* le = lcm_eventlog_read_next_event(log)) {
    Ev e;
    e.eventnum = le->eventnum;
    e.timestamp = le->timestamp;
    e.channel.assign(le->channel, static_cast<std::size_t>(le->channellen));
    const auto* p = static_cast<const std::uint8_t*>(le->data);
    e.data.assign(p, p + le->datalen);
    out.push_back(std::move(e));
    lcm_eventlog_free_event(le);
  }
  lcm_eventlog_destroy(log);
  return out;
}

struct Read {
  std::vector<Ev> events;
  std::vector<std::uint64_t> offsets;  // of each event's sync word
  std::vector<std::uint64_t> skipped;
  std::vector<std::string> errors;  // one per kCorrupt, in order
};

Read read_ours(const std::string& path) {
  Read r;
  LcmLogReader reader;
  EXPECT_EQ(reader.open(path), "");
  LcmLogEvent ev;
  for (int guard = 0; guard < 100000; ++guard) {
    const LcmLogStatus st = reader.next(ev);
    if (st == LcmLogStatus::kEnd) break;
    if (st == LcmLogStatus::kCorrupt) {
      r.errors.push_back(reader.error());
      continue;
    }
    r.events.push_back({ev.eventnum, ev.timestamp, ev.channel, ev.data});
    r.offsets.push_back(ev.offset);
    r.skipped.push_back(ev.skipped);
  }
  EXPECT_EQ(reader.corrupt_events(), r.errors.size());
  return r;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

void put_be32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
}

// Offsets of every event's sync word in a log of `events`, and the file size.
std::vector<std::uint64_t> layout(const std::vector<Ev>& events, std::uint64_t& size) {
  std::vector<std::uint64_t> at;
  size = 0;
  for (const Ev& e : events) {
    at.push_back(size);
    size += LcmLogReader::kHeaderBytes + e.channel.size() + e.data.size();
  }
  return at;
}

TEST(IoLcmLog, RoundTripOfLiblcmLogIsByteIdentical) {
  const std::string path = out_path("roundtrip.lcmlog");
  std::vector<Ev> events = make_events(200, 7);
  write_liblcm(path, events);
  const Read ours = read_ours(path);
  EXPECT_TRUE(ours.errors.empty());
  ASSERT_EQ(ours.events.size(), events.size());
  EXPECT_EQ(ours.events, events);             // what was written
  EXPECT_EQ(ours.events, read_liblcm(path));  // what liblcm reads back
  std::uint64_t size = 0;
  EXPECT_EQ(ours.offsets, layout(events, size));
  EXPECT_EQ(size, std::filesystem::file_size(path));
  for (std::uint64_t s : ours.skipped) EXPECT_EQ(s, 0u);
}

TEST(IoLcmLog, ReadingAllocatesNothingOnceBuffersHaveGrown) {
  const std::string path = out_path("alloc.lcmlog");
  std::vector<Ev> events = make_events(100, 11, 2000);
  write_liblcm(path, events);
  LcmLogEvent ev;
  LcmLogReader reader;
  ASSERT_EQ(reader.open(path), "");
  while (reader.next(ev) == LcmLogStatus::kEvent) {
  }  // grows ev to the largest event
  ASSERT_EQ(reader.open(path), "");
  ASSERT_EQ(reader.next(ev), LcmLogStatus::kEvent);  // the FILE buffer is allocated here
  sextant::AllocationScope scope;
  std::size_t n = 1;
  while (reader.next(ev) == LcmLogStatus::kEvent) ++n;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(n, events.size());
}

TEST(IoLcmLog, TruncationAtEveryByteKeepsCompleteEventsAndNamesTheCut) {
  const std::string full = out_path("small.lcmlog");
  std::vector<Ev> events = make_events(5, 3, 20);
  write_liblcm(full, events);
  std::uint64_t size = 0;
  const std::vector<std::uint64_t> at = layout(events, size);
  const std::string bytes = bytes_of(full);
  ASSERT_EQ(bytes.size(), size);
  const std::string cut = out_path("small_cut.lcmlog");
  for (std::uint64_t len = 0; len <= size; ++len) {
    SCOPED_TRACE("prefix of " + std::to_string(len) + " bytes");
    put_bytes(cut, bytes.substr(0, len));
    std::size_t complete = 0;  // events that end at or before len
    while (complete < at.size() && at[complete] + LcmLogReader::kHeaderBytes +
                                           events[complete].channel.size() +
                                           events[complete].data.size() <=
                                       len)
      ++complete;
    const Read ours = read_ours(cut);
    ASSERT_EQ(ours.events.size(), complete);
    EXPECT_EQ(ours.events, std::vector<Ev>(events.begin(), events.begin() + complete));
    EXPECT_EQ(ours.events, read_liblcm(cut));
    const bool boundary = complete == at.size() ? len == size : len == at[complete];
    if (boundary) {
      EXPECT_TRUE(ours.errors.empty()) << ours.errors.front();
    } else {
      ASSERT_EQ(ours.errors.size(), 1u);
      EXPECT_NE(ours.errors[0].find(cut + ": truncated or corrupt event at byte " +
                                    std::to_string(at[complete]) + ":"),
                std::string::npos)
          << ours.errors[0];
    }
  }
}

TEST(IoLcmLog, HostileLengthFieldsAreReportedWithTheirOffsetThenSkipped) {
  struct Case {
    std::size_t field;  // bytes from the sync word: 20 channel length, 24 data length
    std::uint32_t value;
    const char* what;
  };
  const Case cases[] = {{24, 0x7FFFFFFFu, "data length 2147483647 exceed"},
                        {24, 0x80000000u, "negative data length -2147483648"},
                        {24, 0xFFFFFFFFu, "negative data length -1"},
                        {20, 0u, "channel length 0 outside [1, 999]"},
                        {20, 5000u, "channel length 5000 outside [1, 999]"},
                        {20, 0x7FFFFFFFu, "channel length 2147483647 outside"}};
  std::vector<Ev> events = make_events(3, 5, 50);
  const std::string good = out_path("three.lcmlog");
  write_liblcm(good, events);
  std::uint64_t size = 0;
  const std::vector<std::uint64_t> at = layout(events, size);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::string bytes = bytes_of(good);
    put_be32(bytes, at[1] + c.field, c.value);
    const std::string bad = out_path("hostile.lcmlog");
    put_bytes(bad, bytes);
    const Read ours = read_ours(bad);
    ASSERT_EQ(ours.errors.size(), 1u);
    EXPECT_NE(ours.errors[0].find("at byte " + std::to_string(at[1]) + ": "), std::string::npos)
        << ours.errors[0];
    EXPECT_NE(ours.errors[0].find(c.what), std::string::npos) << ours.errors[0];
    // Resynchronised on the third event's sync word: events 0 and 2, nothing invented.
    ASSERT_EQ(ours.events.size(), 2u);
    EXPECT_EQ(ours.events[0], events[0]);
    EXPECT_EQ(ours.events[1], events[2]);
    EXPECT_EQ(ours.offsets[1], at[2]);
    EXPECT_EQ(ours.skipped[1], at[2] - at[1]);
  }
}

TEST(IoLcmLog, GarbageBetweenEventsIsReportedThenSkipped) {
  std::vector<Ev> events = make_events(20, 9, 100);
  const std::string clean = out_path("clean.lcmlog");
  write_liblcm(clean, events);
  std::uint64_t size = 0;
  const std::vector<std::uint64_t> at = layout(events, size);
  const std::string bytes = bytes_of(clean);
  std::mt19937_64 rng(21);
  std::string dirty;
  std::vector<std::uint64_t> garbage(events.size(), 0);
  std::vector<std::string> expected_errors;
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (i % 3 == 1) {
      // Random bytes, then a partial sync word: never a whole one.
      std::string g(1 + rng() % 64, '\0');
      for (char& ch : g) ch = static_cast<char>(rng() % 0xED);
      g += "\xED\xA1\xDA";
      garbage[i] = g.size();
      expected_errors.push_back("at byte " + std::to_string(dirty.size()) + ": " +
                                std::to_string(g.size()) +
                                " bytes before the next event (at byte " +
                                std::to_string(dirty.size() + g.size()) + ") are not an event");
      dirty += g;
    }
    const std::uint64_t end = i + 1 < at.size() ? at[i + 1] : size;
    dirty += bytes.substr(at[i], end - at[i]);
  }
  const std::string path = out_path("dirty.lcmlog");
  put_bytes(path, dirty);
  const Read ours = read_ours(path);
  EXPECT_EQ(ours.events, events);  // every event, none lost around the garbage
  EXPECT_EQ(ours.skipped, garbage);
  ASSERT_EQ(ours.errors.size(), expected_errors.size());
  for (std::size_t k = 0; k < expected_errors.size(); ++k)
    EXPECT_NE(ours.errors[k].find(expected_errors[k]), std::string::npos) << ours.errors[k];
  // Leading garbage before the first event is reported the same way.
  put_bytes(path, "xyz" + bytes);
  const Read lead = read_ours(path);
  EXPECT_EQ(lead.events, events);
  ASSERT_EQ(lead.errors.size(), 1u);
  EXPECT_NE(lead.errors[0].find("at byte 0: 3 bytes before the next event (at byte 3)"),
            std::string::npos)
      << lead.errors[0];
}

TEST(IoLcmLog, GarbageTailIsReportedOnce) {
  std::vector<Ev> events = make_events(4, 13, 30);
  const std::string path = out_path("tail.lcmlog");
  write_liblcm(path, events);
  std::uint64_t size = 0;
  layout(events, size);
  put_bytes(path, bytes_of(path) + std::string(10, 'x'));
  const Read ours = read_ours(path);
  EXPECT_EQ(ours.events, events);
  ASSERT_EQ(ours.errors.size(), 1u);
  EXPECT_NE(ours.errors[0].find("at byte " + std::to_string(size) + ": 10 bytes"),
            std::string::npos)
      << ours.errors[0];
}

TEST(IoLcmLog, OpenRefusesWhatIsNotARegularFile) {
  LcmLogReader reader;
  EXPECT_EQ(reader.open("/dev/zero"), "/dev/zero: not a regular file");
  EXPECT_FALSE(reader.is_open());
  const std::string dir = out_path("a_directory");
  std::filesystem::create_directories(dir);
  EXPECT_EQ(reader.open(dir), dir + ": not a regular file");
  EXPECT_NE(reader.open(out_path("missing.lcmlog")).find("cannot open"), std::string::npos);
  LcmLogEvent ev;
  EXPECT_EQ(reader.next(ev), LcmLogStatus::kEnd);
}

}  // namespace
