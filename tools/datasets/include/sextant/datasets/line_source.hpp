#pragma once
// Streams the lines of a text file that may be plain, gzip (zlib) or bzip2 (libbz2)
// compressed; the format is detected from the first bytes (1f 8b = gzip, "BZh" = bzip2),
// not from the extension. Nothing is decompressed to disk. Concatenated bzip2 streams
// (pbzip2) are read through.
//
// Errors (see read_policy.hpp): open failure, an empty file (also a compressed stream that
// decodes to no bytes), a corrupt stream, a compressed stream that ends early and a line longer
// than kMaxLineBytes are fatal and reported by error() (file, and line where there is one). A
// last line without '\n' is still delivered.
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "sextant/datasets/read_policy.hpp"

namespace sextant::datasets {

enum class Compression { kNone, kGzip, kBzip2 };

class LineSource {
 public:
  // Longest line accepted [bytes, without '\n']; a CARMEN laser line of 1081 beams is ~10 KB.
  static constexpr std::size_t kMaxLineBytes = 1 << 20;

  // Opens `path`; check ok() / error() afterwards.
  explicit LineSource(std::string path);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  // Next line without its '\n' (and without a trailing '\r'). The view stays valid until
  // the next call. Returns false at end of input or on a fatal error (then error() is set).
  [[nodiscard]] bool next_line(std::string_view& line);

  [[nodiscard]] bool ok() const noexcept { return error_.empty(); }
  [[nodiscard]] const ReadError& error() const noexcept { return error_; }
  [[nodiscard]] std::size_t line_number() const noexcept {
    return line_number_;
  }  // of the last line
  [[nodiscard]] Compression compression() const noexcept { return compression_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

  class Decoder;  // implementation detail: the plain / gzip / bzip2 byte stream

 private:
  bool fill();           // reads more bytes into buffer_; false at end or on error
  bool line_too_long();  // sets the error for the line being read; returns false

  std::string path_;
  ReadError error_;
  Compression compression_ = Compression::kNone;
  std::unique_ptr<Decoder> decoder_;
  std::string buffer_;     // decoded bytes not yet consumed
  std::size_t begin_ = 0;  // start of unconsumed bytes in buffer_
  std::string line_;       // holds a line that straddles refills
  std::size_t line_number_ = 0;
  bool eof_ = false;
};

}  // namespace sextant::datasets
