#include "sextant/datasets/line_source.hpp"

#include <bzlib.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace sextant::datasets {

// One decoder per compression; read() returns bytes read, 0 at a clean end, -1 on error
// (message in `why`).
class LineSource::Decoder {
 public:
  virtual ~Decoder() = default;
  virtual long read(char* dst, std::size_t capacity, std::string& why) = 0;
};

namespace {

constexpr std::size_t kChunk = 1 << 16;

class PlainDecoder final : public LineSource::Decoder {
 public:
  explicit PlainDecoder(std::FILE* f) : f_(f) {}
  ~PlainDecoder() override { std::fclose(f_); }
  long read(char* dst, std::size_t capacity, std::string& why) override {
    std::size_t n = std::fread(dst, 1, capacity, f_);
    if (n == 0 && std::ferror(f_)) {
      why = std::string("read error: ") + std::strerror(errno);
      return -1;
    }
    return static_cast<long>(n);
  }

 private:
  std::FILE* f_;
};

// zlib's inflate over a FILE*: gzip header and trailer checked (windowBits 15 + 32 = auto
// gzip/zlib), concatenated gzip members read through, early end reported.
class GzipDecoder final : public LineSource::Decoder {
 public:
  explicit GzipDecoder(std::FILE* f) : f_(f), in_(kChunk, '\0') {
    std::memset(&z_, 0, sizeof(z_));
    ok_ = inflateInit2(&z_, 15 + 32) == Z_OK;
  }
  ~GzipDecoder() override {
    if (ok_) inflateEnd(&z_);
    std::fclose(f_);
  }
  long read(char* dst, std::size_t capacity, std::string& why) override {
    if (!ok_) {
      why = "zlib initialisation failed";
      return -1;
    }
    z_.next_out = reinterpret_cast<Bytef*>(dst);
    z_.avail_out = static_cast<uInt>(capacity);
    while (z_.avail_out == capacity) {
      if (z_.avail_in == 0) {
        std::size_t n = std::fread(in_.data(), 1, in_.size(), f_);
        if (n == 0) {
          if (std::ferror(f_)) {
            why = std::string("read error: ") + std::strerror(errno);
            return -1;
          }
          if (in_member_) {
            why = "gzip stream truncated (unexpected end of compressed data)";
            return -1;
          }
          return 0;
        }
        z_.next_in = reinterpret_cast<Bytef*>(in_.data());
        z_.avail_in = static_cast<uInt>(n);
      }
      in_member_ = true;
      int rc = inflate(&z_, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) {
        in_member_ = false;
        inflateReset(&z_);  // another gzip member may follow
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        why = std::string("gzip stream corrupt: ") + (z_.msg ? z_.msg : "inflate error");
        return -1;
      }
    }
    return static_cast<long>(capacity - z_.avail_out);
  }

 private:
  std::FILE* f_;
  std::string in_;
  z_stream z_;
  bool ok_ = false;
  bool in_member_ = false;
};

// libbz2's low-level API over a FILE*, reading concatenated streams through.
class Bzip2Decoder final : public LineSource::Decoder {
 public:
  explicit Bzip2Decoder(std::FILE* f) : f_(f), in_(kChunk, '\0') {
    std::memset(&bz_, 0, sizeof(bz_));
    ok_ = BZ2_bzDecompressInit(&bz_, 0, 0) == BZ_OK;
  }
  ~Bzip2Decoder() override {
    if (ok_) BZ2_bzDecompressEnd(&bz_);
    std::fclose(f_);
  }
  long read(char* dst, std::size_t capacity, std::string& why) override {
    if (!ok_) {
      why = "bzip2 initialisation failed";
      return -1;
    }
    bz_.next_out = dst;
    bz_.avail_out = static_cast<unsigned>(capacity);
    while (bz_.avail_out == capacity) {
      if (bz_.avail_in == 0) {
        std::size_t n = std::fread(in_.data(), 1, in_.size(), f_);
        if (n == 0) {
          if (std::ferror(f_)) {
            why = std::string("read error: ") + std::strerror(errno);
            return -1;
          }
          if (in_stream_) {
            why = "bzip2 stream truncated (unexpected end of compressed data)";
            return -1;
          }
          return 0;
        }
        bz_.next_in = in_.data();
        bz_.avail_in = static_cast<unsigned>(n);
      }
      in_stream_ = true;
      int rc = BZ2_bzDecompress(&bz_);
      if (rc == BZ_STREAM_END) {
        in_stream_ = false;
        // A further stream may follow (pbzip2): restart the decoder on the remaining input.
        char* next_in = bz_.next_in;
        unsigned avail_in = bz_.avail_in;
        char* next_out = bz_.next_out;
        unsigned avail_out = bz_.avail_out;
        BZ2_bzDecompressEnd(&bz_);
        std::memset(&bz_, 0, sizeof(bz_));
        if (BZ2_bzDecompressInit(&bz_, 0, 0) != BZ_OK) {
          ok_ = false;
          why = "bzip2 re-initialisation failed";
          return -1;
        }
        bz_.next_in = next_in;
        bz_.avail_in = avail_in;
        bz_.next_out = next_out;
        bz_.avail_out = avail_out;
      } else if (rc != BZ_OK) {
        why = "bzip2 stream corrupt (libbz2 error " + std::to_string(rc) + ")";
        return -1;
      }
    }
    return static_cast<long>(capacity - bz_.avail_out);
  }

 private:
  std::FILE* f_;
  std::string in_;
  bz_stream bz_;
  bool ok_ = false;
  bool in_stream_ = false;
};

}  // namespace

LineSource::LineSource(std::string path) : path_(std::move(path)) {
  error_.file = path_;
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (f == nullptr) {
    error_.message = std::string("cannot open: ") + std::strerror(errno);
    return;
  }
  unsigned char magic[3] = {0, 0, 0};
  std::size_t n = std::fread(magic, 1, 3, f);
  if (n == 0) {
    error_.message = std::ferror(f) ? std::string("read error: ") + std::strerror(errno)
                                    : std::string("empty file");
    std::fclose(f);
    return;
  }
  std::rewind(f);
  if (n >= 2 && magic[0] == 0x1f && magic[1] == 0x8b) {
    compression_ = Compression::kGzip;
    decoder_ = std::make_unique<GzipDecoder>(f);
  } else if (n == 3 && magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') {
    compression_ = Compression::kBzip2;
    decoder_ = std::make_unique<Bzip2Decoder>(f);
  } else {
    decoder_ = std::make_unique<PlainDecoder>(f);
  }
  buffer_.reserve(kChunk);
  // A compressed stream that decodes to nothing is an empty file too (read one chunk now;
  // next_line() starts from it).
  if (compression_ != Compression::kNone && !fill() && error_.empty() && buffer_.empty())
    error_.message = "empty file";
}

LineSource::~LineSource() = default;

bool LineSource::fill() {
  if (eof_ || !error_.empty()) return false;
  // Drop consumed bytes, then append one chunk.
  buffer_.erase(0, begin_);
  begin_ = 0;
  std::size_t old = buffer_.size();
  buffer_.resize(old + kChunk);
  std::string why;
  long n = decoder_->read(buffer_.data() + old, kChunk, why);
  if (n < 0) {
    buffer_.resize(old);
    error_.line = line_number_;
    error_.message = why + " after line " + std::to_string(line_number_);
    return false;
  }
  buffer_.resize(old + static_cast<std::size_t>(n));
  if (n == 0) eof_ = true;
  return n > 0;
}

bool LineSource::line_too_long() {
  error_.line = line_number_ + 1;
  error_.message = "line longer than " + std::to_string(kMaxLineBytes) + " bytes";
  return false;
}

bool LineSource::next_line(std::string_view& line) {
  if (!error_.empty()) return false;
  std::size_t scan_from = begin_;
  for (;;) {
    std::size_t nl = buffer_.find('\n', scan_from);
    if (nl != std::string::npos) {
      if (nl - begin_ > kMaxLineBytes) return line_too_long();
      line_.assign(buffer_, begin_, nl - begin_);
      begin_ = nl + 1;
      break;
    }
    std::size_t pending = buffer_.size() - begin_;
    // A file without line breaks (a binary file, /dev/zero) would otherwise grow the buffer
    // until memory runs out.
    if (pending > kMaxLineBytes) return line_too_long();
    if (!fill()) {
      if (!error_.empty()) return false;
      if (buffer_.size() == begin_) return false;  // clean end
      if (buffer_.size() - begin_ > kMaxLineBytes) return line_too_long();
      line_.assign(buffer_, begin_, std::string::npos);  // last line without '\n'
      begin_ = buffer_.size();
      break;
    }
    scan_from = begin_ + pending;
  }
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  ++line_number_;
  line = line_;
  return true;
}

}  // namespace sextant::datasets
