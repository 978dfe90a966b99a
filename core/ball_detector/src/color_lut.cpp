#include "sextant/ball_detector/color_lut.hpp"

namespace sextant::ball_detector {

ColorLut::ColorLut(const ColorModel& model, int bits)
    : bits_(bits), shift_(8 - bits), table_(std::size_t{1} << (3 * bits)) {
  const int n = 1 << bits;
  for (int ri = 0; ri < n; ++ri) {
    for (int gi = 0; gi < n; ++gi) {
      for (int bi = 0; bi < n; ++bi) {
        const double ll = model.log_likelihood_rgb(bin_centre(ri, bits), bin_centre(gi, bits),
                                                   bin_centre(bi, bits));
        table_[(static_cast<std::size_t>(ri) << (2 * bits)) |
               (static_cast<std::size_t>(gi) << bits) | static_cast<std::size_t>(bi)] =
            static_cast<float>(ll);
      }
    }
  }
}

}  // namespace sextant::ball_detector
