#pragma once
// Lookup table over the RGB cube quantised to `bits` bits per channel: entry (ri, gi, bi) holds
// the model's log-likelihood at the bin centre c = i * s + (s - 1) / 2, s = 2^(8 - bits) (the
// mean of the integer values the bin covers), as float. Built once (2^(3 bits) GMM evaluations);
// a lookup is two shifts, an or and a load. Memory: 4 * 2^(3 bits) bytes (1 MiB at 6 bits).
#include <cstdint>
#include <vector>

#include "sextant/ball_detector/color_model.hpp"

namespace sextant::ball_detector {

class ColorLut {
 public:
  // bits in [1, 8]; the caller validates (BallDetectorConfig::validate).
  ColorLut(const ColorModel& model, int bits);

  [[nodiscard]] int bits() const noexcept { return bits_; }
  [[nodiscard]] static double bin_centre(int index, int bits) noexcept {
    const int s = 1 << (8 - bits);
    return index * s + 0.5 * (s - 1);
  }
  [[nodiscard]] std::size_t index(std::uint8_t r, std::uint8_t g, std::uint8_t b) const noexcept {
    return (static_cast<std::size_t>(r >> shift_) << (2 * bits_)) |
           (static_cast<std::size_t>(g >> shift_) << bits_) | static_cast<std::size_t>(b >> shift_);
  }
  [[nodiscard]] float log_likelihood(std::uint8_t r, std::uint8_t g,
                                     std::uint8_t b) const noexcept {
    return table_[index(r, g, b)];
  }
  [[nodiscard]] float at_bin(int ri, int gi, int bi) const noexcept {
    return table_[(static_cast<std::size_t>(ri) << (2 * bits_)) |
                  (static_cast<std::size_t>(gi) << bits_) | static_cast<std::size_t>(bi)];
  }
  [[nodiscard]] const float* data() const noexcept { return table_.data(); }

 private:
  int bits_;
  int shift_;
  std::vector<float> table_;
};

}  // namespace sextant::ball_detector
