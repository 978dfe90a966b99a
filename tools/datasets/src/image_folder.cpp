#include "sextant/datasets/image_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "sextant/datasets/decimal_time.hpp"
#include "sextant/datasets/line_source.hpp"

namespace sextant::datasets {
namespace fs = std::filesystem;

namespace {

bool is_image_name(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

}  // namespace

std::string read_image_folder(const std::string& dir, ImageFolder& out, ReadPolicy policy) {
  out = ImageFolder{};
  std::error_code ec;
  fs::path root(dir);
  fs::path frames_dir = root / "frames";
  if (!fs::is_directory(frames_dir, ec)) {
    return ReadError{frames_dir.string(), 0,
                     "not a directory (an image folder holds frames/ and times.csv or ball.csv)"}
        .to_string();
  }
  for (const char* name : {"times.csv", "ball.csv"}) {
    if (fs::is_regular_file(root / name, ec)) {
      out.timestamp_file = (root / name).string();
      break;
    }
  }
  if (out.timestamp_file.empty()) {
    return ReadError{root.string(), 0, "no timestamp file (times.csv or ball.csv)"}.to_string();
  }

  std::vector<std::string> images;
  for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
    if (entry.is_regular_file(ec) && is_image_name(entry.path()))
      images.push_back(entry.path().string());
  }
  if (ec) return ReadError{frames_dir.string(), 0, "cannot list: " + ec.message()}.to_string();
  std::sort(images.begin(), images.end());

  // Times: first csv column of every line after the header.
  std::vector<std::int64_t> times;
  LineSource lines(out.timestamp_file);
  std::string_view line;
  bool header = true;
  while (lines.next_line(line)) {
    ++out.stats.lines;
    if (header) {  // "t_unix_s,..." header
      header = false;
      ++out.stats.comment_lines;
      continue;
    }
    if (line.find_first_not_of(" \t") == std::string_view::npos) {
      ++out.stats.comment_lines;
      continue;
    }
    std::string_view first = line.substr(0, line.find(','));
    std::int64_t utime = 0;
    if (!seconds_text_to_utime(first, utime)) {
      ReadError e{out.timestamp_file, lines.line_number(),
                  "field 1 (t): not a decimal time '" + std::string(first.substr(0, 24)) + "'"};
      if (policy == ReadPolicy::kStrict) return e.to_string();
      ++out.stats.skipped_lines;
      if (out.stats.first_errors.size() < ReadStats::kMaxKeptErrors)
        out.stats.first_errors.push_back(std::move(e));
      continue;
    }
    times.push_back(utime);
  }
  if (!lines.error().empty()) return lines.error().to_string();
  if (images.empty()) return ReadError{frames_dir.string(), 0, "no .png/.jpg frames"}.to_string();
  if (times.size() > images.size()) {
    ReadError e{out.timestamp_file, 0,
                std::to_string(times.size()) + " timestamps for " + std::to_string(images.size()) +
                    " frames in " + frames_dir.string()};
    if (policy == ReadPolicy::kStrict) return e.to_string();
    out.stats.skipped_lines += times.size() - images.size();
    if (out.stats.first_errors.size() < ReadStats::kMaxKeptErrors)
      out.stats.first_errors.push_back(std::move(e));
    times.resize(images.size());
  }
  if (times.size() < images.size()) {
    // Stamp the frames past the last row at the median row interval (header comment).
    std::vector<std::int64_t> dt;
    for (std::size_t i = 1; i < times.size(); ++i) dt.push_back(times[i] - times[i - 1]);
    if (!dt.empty()) {
      std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2),
                       dt.end());
      out.frame_interval_us = dt[dt.size() / 2];
    }
    if (out.frame_interval_us <= 0) {
      return ReadError{out.timestamp_file, 0,
                       std::to_string(times.size()) + " timestamps for " +
                           std::to_string(images.size()) + " frames in " + frames_dir.string() +
                           ": the remaining frames need at least 2 increasing timestamps to "
                           "estimate the frame rate"}
          .to_string();
    }
    out.extrapolated_frames = images.size() - times.size();
    while (times.size() < images.size()) times.push_back(times.back() + out.frame_interval_us);
  }
  const std::size_t n = images.size();
  out.frames.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.frames.push_back({images[i], times[i]});
  out.stats.records = n;
  return {};
}

bool png_size(const std::vector<std::uint8_t>& b, int& width, int& height) {
  // PNG signature (8 bytes), then the IHDR chunk: length(4) "IHDR"(4) width(4) height(4),
  // big-endian.
  static constexpr std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 24 || !std::equal(kSig, kSig + 8, b.begin())) return false;
  if (b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R') return false;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
           (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
  };
  std::uint32_t w = be32(16), h = be32(20);
  if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) return false;
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return true;
}

}  // namespace sextant::datasets
