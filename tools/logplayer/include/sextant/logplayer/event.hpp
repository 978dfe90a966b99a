#pragma once
// One message to replay or write: an encoded LCM payload on a channel at a log time.
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::logplayer {

struct Event {
  std::int64_t utime = 0;          // [us] log time that paces the replay (message utime for
                                   // converted inputs, the event timestamp for LCM logs)
  std::string channel;             // source channel name, before --rename
  std::vector<std::uint8_t> data;  // LCM-encoded payload (fingerprint + fields)
};

}  // namespace sextant::logplayer
