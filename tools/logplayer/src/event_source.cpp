#include "sextant/logplayer/event_source.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sextant/image_t.hpp>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/image_folder.hpp"
#include "sextant/datasets/stamp_repair.hpp"
#include "sextant/io/lcm_log_reader.hpp"
#include "sextant/logplayer/reorder_buffer.hpp"

namespace sextant::logplayer {
namespace ds = sextant::datasets;
namespace fs = std::filesystem;

namespace {

std::int64_t window_us(const SourceOptions& o) {
  return static_cast<std::int64_t>(std::llround(std::max(0.0, o.reorder_window_s) * 1e6));
}

// Shared pull loop: fill() pushes raw events into the buffer; next() releases them in order.
class BufferedSource : public EventSource {
 public:
  explicit BufferedSource(std::int64_t window) : buffer_(window) {}
  bool next(Event& ev) final {
    for (;;) {
      if (buffer_.pop(ev, done_)) return true;
      if (done_) return false;
      if (!fill()) done_ = true;
    }
  }
  std::string error() const final { return error_; }
  std::size_t out_of_order() const final { return buffer_.out_of_order(); }

 protected:
  // Pushes at least one event into buffer_, or returns false at the end / on error.
  virtual bool fill() = 0;
  ReorderBuffer buffer_;
  std::string error_;
  bool done_ = false;
};

ds::CarmenStamp* stamp_of(ds::CarmenRecord& r) {
  if (r.type == ds::RecordType::kLaser) return &r.laser.stamp;
  if (r.type == ds::RecordType::kOdometry) return &r.odometry.stamp;
  return nullptr;
}

class CarmenSource final : public BufferedSource {
 public:
  CarmenSource(const std::string& path, const SourceOptions& o)
      : BufferedSource(window_us(o)), reader_(path, o.policy), conv_(o.carmen) {
    if (o.repair_carmen_stamps || !o.no_return_range) first_pass(path, o);
    if (o.no_return_range) no_return_ = ds::NoReturnDetector().detect({}, o.no_return_range);
    if (no_return_.changes_records()) reader_.set_no_return_range(no_return_.range);
  }
  std::size_t skipped() const override { return reader_.stats().skipped_lines; }
  std::size_t stamps_repaired() const override { return repair_.repaired; }
  std::string no_return() const override { return no_return_.describe(); }
  bool fill() override {
    while (reader_.next(rec_)) {
      if (ds::CarmenStamp* s = stamp_of(rec_); s != nullptr && next_stamp_ < repaired_.size()) {
        // The logger stamp was printed the same way, so it moves by the same amount.
        const double shift = static_cast<double>(repaired_[next_stamp_] - s->utime) * 1e-6;
        s->utime = repaired_[next_stamp_++];
        s->ipc_timestamp += shift;
        s->logger_timestamp += shift;
      }
      scratch_.clear();
      convert_record(rec_, conv_, scratch_);
      if (scratch_.empty()) continue;
      for (auto& e : scratch_) buffer_.push(std::move(e));
      return true;
    }
    error_ = reader_.error().to_string();
    return false;
  }

 private:
  // The repair resolves each run of ambiguous stamps against the certain stamps around it,
  // which needs the whole file: one pass reads every stamp in file order, the streaming pass
  // then substitutes them record by record (same reader, same policy, same record sequence).
  // The no-return code is detected over the whole log in the same pass.
  void first_pass(const std::string& path, const SourceOptions& o) {
    ds::CarmenReader pass(path, o.policy);
    ds::CarmenRecord r;
    ds::NoReturnDetector detector;
    while (pass.next(r)) {
      if (r.type == ds::RecordType::kLaser) detector.add(r.laser);
      if (!o.repair_carmen_stamps) continue;
      if (const ds::CarmenStamp* s = stamp_of(r); s != nullptr) repaired_.push_back(s->utime);
    }
    // On a read error the streaming pass reports it where it happens; nothing is repaired.
    if (pass.error().empty()) {
      if (o.repair_carmen_stamps) repair_ = ds::repair_dropped_leading_zeros(repaired_);
      no_return_ = detector.detect(pass.params());
    }
    if (!repair_.applied) repaired_.clear();
  }

  ds::CarmenReader reader_;
  CarmenConversion conv_;
  ds::CarmenRecord rec_;
  std::vector<Event> scratch_;
  std::vector<std::int64_t> repaired_;  // repaired utime of every laser/odometry record, file order
  std::size_t next_stamp_ = 0;
  ds::StampRepairStats repair_;
  ds::NoReturnCode no_return_;
};

class LcmLogSource final : public BufferedSource {
 public:
  LcmLogSource(const std::string& path, const SourceOptions& o) : BufferedSource(window_us(o)) {
    open_error_ = log_.open(path);
  }
  const std::string& open_error() const { return open_error_; }
  std::size_t skipped() const override { return 0; }
  bool fill() override {
    switch (log_.next(event_)) {
      case sextant::io::LcmLogStatus::kEnd:
        return false;
      case sextant::io::LcmLogStatus::kCorrupt:
        // A converted log must hold every input event: truncated events and garbage between
        // events end the replay with the reader's message (it names the byte offset).
        error_ = log_.error();
        return false;
      case sextant::io::LcmLogStatus::kEvent:
        break;
    }
    Event ev;
    ev.utime = event_.timestamp;
    ev.channel = event_.channel;
    ev.data = event_.data;
    buffer_.push(std::move(ev));
    return true;
  }

 private:
  sextant::io::LcmLogReader log_;
  sextant::io::LcmLogEvent event_;  // reused for every event
  std::string open_error_;
};

class ImageFolderSource final : public BufferedSource {
 public:
  ImageFolderSource(ds::ImageFolder folder, const SourceOptions& o)
      : BufferedSource(window_us(o)), folder_(std::move(folder)), opt_(o) {}
  std::size_t skipped() const override { return folder_.stats.skipped_lines + bad_images_; }
  std::string notice() const override {
    if (folder_.extrapolated_frames == 0) return "";
    const std::size_t n = folder_.frames.size();
    return "stamped the last " + std::to_string(folder_.extrapolated_frames) + " of " +
           std::to_string(n) + " frames past the end of " + folder_.timestamp_file +
           " at its median interval of " + std::to_string(folder_.frame_interval_us) + " us";
  }
  bool fill() override {
    while (index_ < folder_.frames.size()) {
      const ds::ImageFrame& f = folder_.frames[index_++];
      std::string why;
      Event ev;
      if (encode_frame(f, ev, why)) {
        buffer_.push(std::move(ev));
        return true;
      }
      if (opt_.policy == ds::ReadPolicy::kStrict) {
        error_ = f.path + ": " + why;
        return false;
      }
      ++bad_images_;
    }
    return false;
  }

 private:
  bool encode_frame(const ds::ImageFrame& f, Event& ev, std::string& why) {
    std::ifstream in(f.path, std::ios::binary);
    if (!in) {
      why = "cannot open";
      return false;
    }
    std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    sextant::image_t img;
    img.utime = f.utime;
    img.frame = opt_.camera_frame;
    if (opt_.image_raw_rgb) {
      cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (bgr.empty()) {
        why = "not a decodable image";
        return false;
      }
      cv::Mat rgb;
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      img.width = rgb.cols;
      img.height = rgb.rows;
      img.row_stride = rgb.cols * 3;
      img.encoding = sextant::image_t::ENCODING_RGB8;
      img.data.resize(static_cast<std::size_t>(img.row_stride) *
                      static_cast<std::size_t>(img.height));
      for (int r = 0; r < rgb.rows; ++r) {
        std::copy(rgb.ptr<std::uint8_t>(r), rgb.ptr<std::uint8_t>(r) + img.row_stride,
                  img.data.begin() + static_cast<std::ptrdiff_t>(r) * img.row_stride);
      }
    } else {
      int w = 0, h = 0;
      if (ds::png_size(bytes, w, h)) {
        img.encoding = sextant::image_t::ENCODING_PNG;
      } else if (bytes.size() > 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff) {
        img.encoding = sextant::image_t::ENCODING_JPEG;  // size unknown without decoding: 0
      } else {
        why = "neither PNG nor JPEG";
        return false;
      }
      img.width = w;
      img.height = h;
      img.row_stride = 0;
      img.data = std::move(bytes);
    }
    img.size = static_cast<int32_t>(img.data.size());
    encode_event(img, img.utime, opt_.carmen.channels.camera, ev);
    return true;
  }

  ds::ImageFolder folder_;
  SourceOptions opt_;
  std::size_t index_ = 0;
  std::size_t bad_images_ = 0;
};

}  // namespace

InputKind detect_input(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return InputKind::kImageFolder;
  std::ifstream in(path, std::ios::binary);
  unsigned char b[4] = {0, 0, 0, 0};
  if (in.read(reinterpret_cast<char*>(b), 4)) {
    std::uint32_t magic = (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
                          (std::uint32_t{b[2]} << 8) | b[3];
    if (magic == sextant::io::LcmLogReader::kSyncWord) return InputKind::kLcmLog;
  }
  return InputKind::kCarmen;
}

std::unique_ptr<EventSource> open_event_source(const std::string& path,
                                               const SourceOptions& options, std::string& error) {
  error.clear();
  switch (detect_input(path)) {
    case InputKind::kImageFolder: {
      ds::ImageFolder folder;
      error = ds::read_image_folder(path, folder, options.policy);
      if (!error.empty()) return nullptr;
      return std::make_unique<ImageFolderSource>(std::move(folder), options);
    }
    case InputKind::kLcmLog: {
      auto src = std::make_unique<LcmLogSource>(path, options);
      if (!src->open_error().empty()) {
        error = src->open_error();
        return nullptr;
      }
      return src;
    }
    case InputKind::kCarmen: {
      // Open errors (missing file, empty file) surface on the first read; probe here so the
      // caller gets them before any output is created.
      ds::LineSource probe(path);
      if (!probe.ok()) {
        error = probe.error().to_string();
        return nullptr;
      }
      return std::make_unique<CarmenSource>(path, options);
    }
  }
  return nullptr;
}

}  // namespace sextant::logplayer
