#pragma once
// Error policy and diagnostics shared by every dataset reader in sextant::datasets.
//
// Policy (the same for all readers):
//  - Stream-level faults are always fatal: missing/unreadable file, empty file, a gzip or
//    bzip2 stream that is corrupt or ends early. The reader stops; error() names the file
//    (and the last line read).
//  - Line-level faults (truncated line, wrong beam count, non-numeric field, NaN/inf,
//    non-text bytes, unrecognised line) depend on ReadPolicy:
//      kStrict  (default): the reader stops at the first one; error() = "file:line: what".
//      kLenient: the line is skipped and counted in ReadStats::skipped_lines; the first
//                kMaxKeptErrors messages are kept in ReadStats::first_errors.
//  - Well-formed lines of message types the reader does not decode (SYNC, TRUEPOS, NMEA...)
//    and '#' comments are never errors; they are counted in ReadStats.
#include <cstddef>
#include <string>
#include <vector>

namespace sextant::datasets {

enum class ReadPolicy { kStrict, kLenient };

// One diagnostic. line is 1-based; 0 when the fault is not tied to a line (e.g. open failed).
struct ReadError {
  std::string file;
  std::size_t line = 0;
  std::string message;

  [[nodiscard]] bool empty() const noexcept { return message.empty(); }
  // "file:line: message" (or "file: message" when line == 0); "" when there is no error.
  [[nodiscard]] std::string to_string() const;
};

struct ReadStats {
  static constexpr std::size_t kMaxKeptErrors = 10;
  std::size_t lines = 0;                // physical lines read so far
  std::size_t records = 0;              // records delivered by next()
  std::size_t comment_lines = 0;        // '#' lines and blank lines
  std::size_t unknown_lines = 0;        // well-formed lines of message types not decoded
  std::size_t skipped_lines = 0;        // malformed lines skipped (kLenient only)
  std::vector<ReadError> first_errors;  // the first kMaxKeptErrors skipped-line errors
};

}  // namespace sextant::datasets
