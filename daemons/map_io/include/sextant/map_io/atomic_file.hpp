#pragma once
// Crash-safe file replacement: readers see either the old file or the complete new one.
#include <filesystem>
#include <string>
#include <string_view>

namespace sextant::map_io {

// Writes `bytes` to a temporary file in the same directory as `path` (so rename(2) stays on
// one filesystem), fsyncs it, renames it over `path`, then fsyncs the directory.
// Returns "" on success, else "<path>: <what failed>: <strerror>"; the temporary is removed
// on failure. The directory must exist.
[[nodiscard]] std::string write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// Reads a whole file. Returns "" on success, else "<path>: <reason>".
[[nodiscard]] std::string read_whole_file(const std::filesystem::path& path, std::string& out);

}  // namespace sextant::map_io
