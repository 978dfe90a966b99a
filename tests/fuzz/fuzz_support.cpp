#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace sextant::fuzz {
namespace {

struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    path = base / ("sextant-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path, ec);
    if (ec) fail("fuzz_support", "cannot create " + path.string() + ": " + ec.message());
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

void fail(const char* where, const std::string& what) {
  std::fprintf(stderr, "%s: invariant violated: %s\n", where, what.c_str());
  std::fflush(stderr);
  std::abort();
}

const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

std::string write_scratch(std::string_view name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) fail("fuzz_support", "cannot write " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size)
    fail("fuzz_support", "short write " + path);
  std::fclose(f);
  return path;
}

}  // namespace sextant::fuzz
