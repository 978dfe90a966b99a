// sextant-train-color: learns a ball colour model (GMM by EM, optional background GMM) from
// labelled pixels and writes the model file the tracker tools read.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/ball_detector/color_training.hpp"
#include "sextant/color_training/labelled_pixels.hpp"
#include "sextant/io/color_model_file.hpp"
#include "sextant/io/params.hpp"

namespace sb = sextant::ball_detector;
namespace ct = sextant::color_training;

namespace {

const char* kAbout =
    R"(Learns a ball colour model: a Gaussian mixture (EM, k-means++ start, restarts) over ball pixels
and, unless --one-class, a background mixture; a pixel is ball when its log-likelihood ratio
(or log-likelihood, one-class) reaches the threshold that keeps --recall of the ball pixels.
Writes the model file (--out) the tracker daemon and sextant-track-render read, and prints the
colour-space selection, the fitted mixtures and the training recall.

Ball pixels: at least one of --pixels, --regions, --mask (--mask may be repeated). Background
pixels: those outside the regions or masks, or --background-frames (with --pixels; the ball is a
small fraction of a frame, so frames approximate background).
Exit status: 0 ok, 1 bad input or training failure, 2 usage error.)";

struct Options {
  std::string out, pixels, regions, data_dir, bg_dir, space = "auto";
  std::string mask;                // one --mask from a config file
  std::vector<std::string> masks;  // every --mask of the command line
  bool one_class = false;
  std::string components = "3";  // "auto": BIC over 1..6
  int bg_components = 3;
  double recall = 0.95, margin = 2.0;
  int bg_stride = 3;
  std::int64_t seed = 1;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "sextant-train-color: command line: %s (see --help)\n", msg.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  // --mask may be repeated, and a table entry holds one value: every --mask is taken out of the
  // command line here, the table parses the rest.
  std::vector<const char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--mask") {
      if (i + 1 >= argc) usage_error("--mask needs a value");
      o.masks.emplace_back(argv[++i]);
    } else if (a.substr(0, 7) == "--mask=") {
      o.masks.emplace_back(a.substr(7));
    } else {
      args.push_back(argv[i]);
    }
  }
  sextant::io::ParamTable p;
  p.add("out", "model file to write (required)", &o.out);
  p.add("pixels", "labelled ball pixels \"r,g,b\" with a header (course w1/ball_pixels_rgb.csv)",
        &o.pixels);
  p.add("regions",
        "shapes per image: \"image,circle,cx,cy,r\" or \"image,rect,x0,y0,w,h\" (pixels outside "
        "every shape by --margin are background samples)",
        &o.regions);
  p.add("data_dir",
        "folder the regions file's relative image paths start from; empty: the regions file's "
        "folder",
        &o.data_dir);
  p.add(
      "mask",
      "IMAGE:MASK.png, mask non-zero = ball, the rest background (repeatable on the command line)",
      &o.mask);
  p.add("background_frames",
        "every --bg-stride-th pixel of each *.png in this folder is background", &o.bg_dir);
  p.add("one_class", "fit no background model", &o.one_class);
  p.add_choice<std::string>("color_space",
                            "colour space; auto picks the best 2-fold cross-validated balanced "
                            "accuracy",
                            &o.space,
                            {{"auto", "auto"}, {"rgb", "rgb"}, {"ycrcb", "ycrcb"}, {"hsv", "hsv"}});
  p.add_choice<std::string>("components", "ball components; auto: BIC over 1..6", &o.components,
                            {{"auto", "auto"},
                             {"1", "1"},
                             {"2", "2"},
                             {"3", "3"},
                             {"4", "4"},
                             {"5", "5"},
                             {"6", "6"},
                             {"7", "7"},
                             {"8", "8"}});
  p.add("bg_components", "background components", &o.bg_components, 1, 8);
  p.add("recall", "fraction of ball pixels kept by the threshold", &o.recall, 1e-6, 1.0);
  p.add("margin", "background samples start this far outside a region [px]", &o.margin, 0.0, 1e4);
  p.add("bg_stride", "background subsampling (every N-th pixel)", &o.bg_stride, 1, 1 << 20);
  p.add("seed", "EM seed", &o.seed, std::int64_t{0}, std::numeric_limits<std::int64_t>::max());
  sextant::io::parse_command_line_or_exit(p, static_cast<int>(args.size()), args.data(),
                                          "sextant-train-color", kAbout);
  if (!o.mask.empty()) o.masks.insert(o.masks.begin(), o.mask);
  if (o.out.empty()) usage_error("--out is required");
  if (o.pixels.empty() && o.regions.empty() && o.masks.empty())
    usage_error("give --pixels, --regions or --mask");
  for (const auto& m : o.masks)
    if (m.find(':') == std::string::npos) usage_error("--mask wants IMAGE:MASK, got " + m);
  return o;
}

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "sextant-train-color: %s\n", msg.c_str());
  std::exit(1);
}

sextant::gmm::EmConfig em_config(const Options& o, std::size_t n, int k) {
  sextant::gmm::EmConfig c;
  c.max_samples = std::max<std::size_t>(n, 2);
  c.max_components = 8;
  c.components = k;
  c.seed = static_cast<std::uint64_t>(o.seed);
  return c;
}

// Columns with parity p (0/1) of x.
ct::Pixels fold(const ct::Pixels& x, int p) {
  ct::Pixels f(3, (x.cols() + 1 - p) / 2);
  for (Eigen::Index i = p, j = 0; i < x.cols(); i += 2, ++j) f.col(j) = x.col(i);
  return f;
}

struct Accuracy {
  double recall = 0, false_accept = 0;
  [[nodiscard]] double balanced() const { return 0.5 * (recall + 1.0 - false_accept); }
};

double accept_rate(const sb::ColorModel& m, const ct::Pixels& x) {
  if (x.cols() == 0) return 0.0;
  long n = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    n += m.log_likelihood_rgb(x(0, i), x(1, i), x(2, i)) >= m.threshold;
  return static_cast<double>(n) / static_cast<double>(x.cols());
}

sb::ColorModel train(const Options& o, const ct::Pixels& pos, const ct::Pixels& neg,
                     sb::ColorSpace s, int k, sextant::gmm::FitResult<3>* fit,
                     sextant::gmm::FitResult<3>* bg_fit) {
  const auto cfg = em_config(o, std::max<std::size_t>(pos.cols(), neg.cols()), k);
  if (o.one_class || neg.cols() == 0) {
    auto t = sb::train_color_model(pos, s, cfg, o.recall);
    if (!t.fit.ok()) fail("EM failed on the ball pixels (too few or degenerate samples)");
    if (fit) *fit = t.fit;
    return t.model;
  }
  auto t = sb::train_two_class_model(pos, neg, s, cfg, o.bg_components, o.recall);
  if (!t.fit.ok() || !t.background_fit.ok()) fail("EM failed (too few or degenerate samples)");
  if (fit) *fit = t.fit;
  if (bg_fit) *bg_fit = t.background_fit;
  return t.model;
}

Accuracy cross_validate(const Options& o, const ct::Pixels& pos, const ct::Pixels& neg,
                        sb::ColorSpace s, int k) {
  Accuracy acc;
  for (int p = 0; p < 2; ++p) {
    const sb::ColorModel m = train(o, fold(pos, p), fold(neg, p), s, k, nullptr, nullptr);
    acc.recall += 0.5 * accept_rate(m, fold(pos, 1 - p));
    acc.false_accept += 0.5 * accept_rate(m, fold(neg, 1 - p));
  }
  return acc;
}

void print_mixture(const char* what, const sextant::gmm::GaussianMixture<3>& m) {
  for (int i = 0; i < m.components(); ++i) {
    const auto& c = m.component(i);
    std::printf("  %s %d: weight %.4f mean (%.2f, %.2f, %.2f) sd (%.2f, %.2f, %.2f)\n", what, i,
                m.weight(i), c.mean()(0), c.mean()(1), c.mean()(2), std::sqrt(c.covariance()(0, 0)),
                std::sqrt(c.covariance()(1, 1)), std::sqrt(c.covariance()(2, 2)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::vector<double> pos_v, neg_v;
  if (!o.pixels.empty()) {
    ct::Pixels p;
    if (auto e = sextant::io::read_pixel_csv(o.pixels, p); !e.empty()) fail(e);
    for (Eigen::Index i = 0; i < p.cols(); ++i)
      pos_v.insert(pos_v.end(), {p(0, i), p(1, i), p(2, i)});
  }
  if (!o.regions.empty()) {
    std::vector<ct::RegionLabel> labels;
    if (auto e = ct::read_regions(o.regions, labels, o.data_dir); !e.empty()) fail(e);
    if (auto e = ct::collect_region_pixels(labels, o.margin, o.bg_stride, pos_v, neg_v); !e.empty())
      fail(e);
  }
  for (const auto& m : o.masks) {
    const auto colon = m.find(':');  // present: checked by parse()
    if (auto e = ct::collect_mask_pixels(m.substr(0, colon), m.substr(colon + 1), o.bg_stride,
                                         pos_v, neg_v);
        !e.empty())
      fail(e);
  }
  if (!o.bg_dir.empty()) {
    std::vector<std::string> frames;
    std::error_code ec;
    for (const auto& f : std::filesystem::directory_iterator(o.bg_dir, ec))
      if (f.path().extension() == ".png") frames.push_back(f.path().string());
    if (ec || frames.empty()) fail(o.bg_dir + ": no *.png frames");
    std::sort(frames.begin(), frames.end());
    if (auto e = ct::collect_frame_pixels(frames, o.bg_stride, neg_v); !e.empty()) fail(e);
  }
  const ct::Pixels pos = ct::to_matrix(pos_v),
                   neg = o.one_class ? ct::Pixels(3, 0) : ct::to_matrix(neg_v);
  if (pos.cols() < 20)
    fail("only " + std::to_string(pos.cols()) + " ball pixels; need at least 20");
  if (!o.one_class && neg.cols() == 0)
    fail("no background pixels: give --background-frames, --regions or --mask, or --one-class");
  std::printf("ball pixels %ld, background pixels %ld\n", static_cast<long>(pos.cols()),
              static_cast<long>(neg.cols()));

  int k = o.components == "auto" ? 0 : std::stoi(o.components);
  const sb::ColorSpace spaces[3] = {sb::ColorSpace::kRgb, sb::ColorSpace::kYCrCb,
                                    sb::ColorSpace::kHsv};
  sb::ColorSpace chosen =
      o.space == "auto" ? sb::ColorSpace::kRgb : *sb::parse_color_space(o.space);
  if (o.space == "auto") {
    double best = -1;
    std::printf("colour space selection (2-fold cross-validation, K=%d, recall target %.3f):\n",
                k ? k : 3, o.recall);
    for (auto s : spaces) {
      const Accuracy a = cross_validate(o, pos, neg, s, k ? k : 3);
      std::printf(
          "  %-5s held-out ball recall %.4f, background accepted %.5f, balanced accuracy %.4f\n",
          std::string(sb::color_space_name(s)).c_str(), a.recall, a.false_accept, a.balanced());
      if (a.balanced() > best) {
        best = a.balanced();
        chosen = s;
      }
    }
    std::printf("  chosen: %s (highest balanced accuracy)\n",
                std::string(sb::color_space_name(chosen)).c_str());
  }
  if (k == 0) {
    auto cfg = em_config(o, pos.cols(), 3);
    sextant::gmm::EmTrainer<3> em(cfg);
    const auto x = sb::convert_samples(pos, chosen);
    double best = INFINITY;
    std::printf("BIC over K (ball pixels, %s):\n",
                std::string(sb::color_space_name(chosen)).c_str());
    for (int kk = 1; kk <= 6; ++kk) {
      const auto f = em.fit(x, kk);
      if (!f.ok()) continue;
      std::printf("  K=%d log-likelihood %.2f BIC %.2f\n", kk, f.log_likelihood, f.bic);
      if (f.bic < best) {
        best = f.bic;
        k = kk;
      }
    }
    if (k == 0) fail("EM failed for every K");
  }
  sextant::gmm::FitResult<3> fit, bg_fit;
  const sb::ColorModel model = train(o, pos, neg, chosen, k, &fit, &bg_fit);
  std::printf("model: color_space %s, K=%d, threshold %.4f (%s)\n",
              std::string(sb::color_space_name(chosen)).c_str(), k, model.threshold,
              model.has_background ? "log-likelihood ratio" : "log-likelihood");
  std::printf("  ball EM: log-likelihood %.3f (mean %.4f), BIC %.2f, %d iterations, %s\n",
              fit.log_likelihood, fit.mean_log_likelihood, fit.bic, fit.iterations,
              fit.converged ? "converged" : "max iterations");
  print_mixture("ball", model.mixture);
  if (model.has_background) {
    std::printf("  background EM: K=%d log-likelihood %.3f (mean %.4f), BIC %.2f\n",
                model.background.components(), bg_fit.log_likelihood, bg_fit.mean_log_likelihood,
                bg_fit.bic);
    print_mixture("background", model.background);
  }
  std::printf("  training ball recall %.4f, background accepted %.5f\n", accept_rate(model, pos),
              accept_rate(model, neg));
  if (auto e = sextant::io::write_color_model(o.out, model); !e.empty()) fail(e);
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}
