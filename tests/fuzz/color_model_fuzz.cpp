// Colour model files (tools/color_training: read_color_model, what the tracker loads).
// Checks, for a file that reads: 1..kMaxComponents components per mixture with positive
// weights summing to 1, a finite threshold, a finite score at a few colours; written back
// (write_color_model) and read again, the same scores.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sextant/io/color_model_file.hpp"

namespace {
namespace sb = sextant::ball_detector;

void check_mixture(const sextant::gmm::GaussianMixture<3>& m) {
  SEXTANT_FUZZ_CHECK(m.components() >= 1 && m.components() <= sextant::gmm::kMaxComponents,
                     "component count");
  double sum = 0.0;
  for (int i = 0; i < m.components(); ++i) {
    SEXTANT_FUZZ_CHECK(m.weight(i) > 0 && std::isfinite(m.weight(i)), "weight");
    sum += m.weight(i);
  }
  SEXTANT_FUZZ_CHECK(std::abs(sum - 1.0) <= 1e-6, "weights sum to " + std::to_string(sum));
}

constexpr double kColours[][3] = {
    {0, 0, 0}, {255, 255, 255}, {200, 40, 30}, {30, 160, 60}, {128, 128, 128}};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sextant::fuzz::write_scratch("model.txt", data, size);
  sb::ColorModel model;
  if (!sextant::io::read_color_model(path, model).empty()) return 0;
  check_mixture(model.mixture);
  if (model.has_background) check_mixture(model.background);
  SEXTANT_FUZZ_CHECK(std::isfinite(model.threshold), "threshold");
  const std::string copy = (sextant::fuzz::scratch_dir() / "model_copy.txt").string();
  const std::string werr = sextant::io::write_color_model(copy, model);
  SEXTANT_FUZZ_CHECK(werr.empty(), "cannot write back a model it read: " + werr);
  sb::ColorModel back;
  const std::string rerr = sextant::io::read_color_model(copy, back);
  SEXTANT_FUZZ_CHECK(rerr.empty(), "cannot read back a model it wrote: " + rerr);
  SEXTANT_FUZZ_CHECK(back.space == model.space && back.has_background == model.has_background &&
                         back.threshold == model.threshold,
                     "round trip changed the model's header");
  for (const auto& c : kColours) {
    const double a = model.log_likelihood_rgb(c[0], c[1], c[2]);
    const double b = back.log_likelihood_rgb(c[0], c[1], c[2]);
    // A model may put so little mass at a colour that exp underflows: -inf is a valid score
    // there, NaN never.
    SEXTANT_FUZZ_CHECK(!std::isnan(a), "NaN score");
    SEXTANT_FUZZ_CHECK(
        a == b || std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)),
        "round trip changed a score: " + std::to_string(a) + " vs " + std::to_string(b));
  }
  return 0;
}
