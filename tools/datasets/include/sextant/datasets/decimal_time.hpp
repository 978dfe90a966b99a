#pragma once
// Exact conversion of a decimal seconds text ("976052857.337284") to integer microseconds.
#include <cstdint>
#include <string_view>

namespace sextant::datasets {

// Integer seconds * 1e6 + the first 6 fraction digits, rounded half away from zero on the 7th
// digit; an optional leading '-' applies to the whole value. Returns false (leaving `utime`
// unchanged) unless `text` is [-]digits[.digits] with at least one digit and fits in int64.
[[nodiscard]] bool seconds_text_to_utime(std::string_view text, std::int64_t& utime) noexcept;

}  // namespace sextant::datasets
