#pragma once
// Crash-safe file replacement: readers see either the old file or the complete new one.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace sextant::map_io {

// Writes `bytes` to a temporary file in the same directory as `path` (so rename(2) stays on
// one filesystem), fsyncs it, renames it over `path`, then fsyncs the directory.
// Returns "" on success, else "<path>: <what failed>: <strerror>"; the temporary is removed
// on failure. The directory must exist.
[[nodiscard]] std::string write_file_atomically(const std::filesystem::path& path,
                                                std::string_view bytes);

// The name write_file_atomically() gives its temporary for `target_name`:
// "." + target_name + ".tmp." + 6 characters from mkstemp ([A-Za-z0-9]).
[[nodiscard]] bool is_atomic_temp_name(std::string_view name);

// Removes the temporaries a killed writer left in `dir`: regular files whose name
// is_atomic_temp_name() accepts; nothing else is touched (not other files, not subfolders).
// For directories one process owns (a mapper's snapshot_dir), at its start. Returns the number
// removed; `error` gets "<dir>: <reason>" when the folder cannot be listed or a file not removed.
std::size_t remove_atomic_temp_files(const std::filesystem::path& dir, std::string& error);

// The default bound of read_whole_file(): the largest map image a reader accepts (2^28 cells of
// a 16-bit P5, grid_map.hpp's kMaxCells) plus 1 MiB of header; the ROS map YAML is read with
// kMaxYamlFileBytes.
inline constexpr std::size_t kMaxFileBytes = (std::size_t{1} << 29) + (std::size_t{1} << 20);
inline constexpr std::size_t kMaxYamlFileBytes = std::size_t{1} << 20;  // 1 MiB

// Reads a whole regular file of at most `max_bytes`. Returns "" on success, else
// "<path>: <reason>": no such file, a directory, not a regular file (a FIFO, /dev/zero, a
// socket: refused without reading, never blocks), larger than `max_bytes` (refused from its size
// before reading), or an I/O error.
[[nodiscard]] std::string read_whole_file(const std::filesystem::path& path, std::string& out,
                                          std::size_t max_bytes = kMaxFileBytes);

}  // namespace sextant::map_io
