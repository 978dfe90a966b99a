#include "sextant/datasets/decimal_time.hpp"

#include <limits>

namespace sextant::datasets {

bool seconds_text_to_utime(std::string_view text, std::int64_t& utime) noexcept {
  bool negative = false;
  std::size_t i = 0;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) {
    negative = text[i] == '-';
    ++i;
  }
  constexpr std::int64_t kMaxSeconds = std::numeric_limits<std::int64_t>::max() / 1'000'000 - 1;
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++digits) {
    seconds = seconds * 10 + (text[i] - '0');
    if (seconds > kMaxSeconds) return false;
  }
  std::int64_t micros = 0;
  int fraction_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++digits) {
      if (fraction_digits < 6) {
        micros = micros * 10 + (text[i] - '0');
      } else if (fraction_digits == 6) {
        round_up = text[i] >= '5';  // half away from zero on the 7th digit
      }
      ++fraction_digits;
    }
  }
  if (digits == 0 || i != text.size()) return false;
  for (int k = fraction_digits; k < 6; ++k) micros *= 10;
  std::int64_t value = seconds * 1'000'000 + micros + (round_up ? 1 : 0);
  utime = negative ? -value : value;
  return true;
}

}  // namespace sextant::datasets
