#pragma once
// Releases events in utime order using a bounded window of log time (a min-heap on
// (utime, arrival order), so equal times keep their input order).
#include <cstddef>
#include <cstdint>
#include <queue>
#include <vector>

#include "sextant/logplayer/event.hpp"

namespace sextant::logplayer {

class ReorderBuffer {
 public:
  explicit ReorderBuffer(std::int64_t window_us) : window_us_(window_us) {}

  void push(Event&& ev) {
    if (ev.utime > newest_) newest_ = ev.utime;
    heap_.push(Item{ev.utime, seq_++, std::move(ev)});
  }
  // Pops the oldest event if it is at least window_us older than the newest one pushed, or if
  // `draining` (input finished). Returns false when nothing may be released yet.
  [[nodiscard]] bool pop(Event& out, bool draining) {
    if (heap_.empty()) return false;
    if (!draining && heap_.top().utime > newest_ - window_us_) return false;
    // priority_queue::top() is const; the moved-from item is popped right away.
    Item& top = const_cast<Item&>(heap_.top());
    out = std::move(top.ev);
    heap_.pop();
    if (has_released_ && out.utime < last_released_) ++out_of_order_;
    if (!has_released_ || out.utime > last_released_) last_released_ = out.utime;
    has_released_ = true;
    return true;
  }
  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] std::size_t out_of_order() const { return out_of_order_; }

 private:
  struct Item {
    std::int64_t utime;
    std::uint64_t seq;
    Event ev;
  };
  struct Later {
    bool operator()(const Item& a, const Item& b) const {
      return a.utime != b.utime ? a.utime > b.utime : a.seq > b.seq;
    }
  };
  std::int64_t window_us_;
  std::int64_t newest_ = INT64_MIN;
  std::uint64_t seq_ = 0;
  std::int64_t last_released_ = 0;
  bool has_released_ = false;
  std::size_t out_of_order_ = 0;
  std::priority_queue<Item, std::vector<Item>, Later> heap_;
};

}  // namespace sextant::logplayer
