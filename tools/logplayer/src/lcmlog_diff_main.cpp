// sextant-lcmlog-diff A.lcmlog B.lcmlog: compares two LCM event logs message by message
// (channel and payload bytes, in order; event timestamps are ignored since a recording has
// receive times). Exit 0 when identical, 1 when they differ (first difference and per-channel
// counts printed), 2 on a bad command line or an unreadable, truncated or corrupt file (the
// message names the byte offset of the bad event).
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "sextant/io/lcm_log_reader.hpp"
#include "sextant/io/params.hpp"

namespace {

struct Msg {
  std::string channel;
  std::vector<unsigned char> data;
};

bool load(const std::string& path, const std::set<std::string>& ignore, std::vector<Msg>& out) {
  sextant::io::LcmLogReader log;
  if (const std::string err = log.open(path); !err.empty()) {
    std::cerr << "sextant-lcmlog-diff: " << err << "\n";
    return false;
  }
  sextant::io::LcmLogEvent e;
  for (;;) {
    const sextant::io::LcmLogStatus st = log.next(e);
    if (st == sextant::io::LcmLogStatus::kEnd) break;
    if (st == sextant::io::LcmLogStatus::kCorrupt) {
      std::cerr << "sextant-lcmlog-diff: " << log.error() << "\n";
      return false;
    }
    if (ignore.count(e.channel)) continue;
    out.push_back({e.channel, std::vector<unsigned char>(e.data.begin(), e.data.end())});
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files(2), ignored;
  sextant::io::ParamTable params;
  params.add_positional("a", "the first LCM log", &files[0]);
  params.add_positional("b", "the second LCM log", &files[1]);
  params.add_repeated("ignore", "a channel left out of the comparison (repeatable)", &ignored);
  sextant::io::parse_command_line_or_exit(
      params, argc, argv, "sextant-lcmlog-diff",
      "Compares channel and payload of every event, in order (timestamps ignored).\n"
      "Exit 0 identical, 1 different, 2 bad command line or unreadable/corrupt file.");
  const std::set<std::string> ignore(ignored.begin(), ignored.end());
  std::vector<Msg> a, b;
  if (!load(files[0], ignore, a) || !load(files[1], ignore, b)) return 2;
  std::map<std::string, std::pair<std::size_t, std::size_t>> counts;
  for (const auto& m : a) ++counts[m.channel].first;
  for (const auto& m : b) ++counts[m.channel].second;
  std::size_t first_diff = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i].channel != b[i].channel || a[i].data != b[i].data) {
      first_diff = i;
      break;
    }
  }
  const bool same = a.size() == b.size() && first_diff == a.size();
  std::cout << (same ? "identical" : "DIFFERENT") << ": " << a.size() << " vs " << b.size()
            << " messages\n";
  for (const auto& [ch, n] : counts)
    std::cout << "  " << ch << ": " << n.first << " vs " << n.second << "\n";
  if (!same) std::cout << "first difference at message " << first_diff << "\n";
  return same ? 0 : 1;
}
