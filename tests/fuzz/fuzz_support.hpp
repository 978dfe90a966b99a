#pragma once
// What every fuzz target of tests/fuzz shares: scratch files for readers that take a path, and
// the check that turns a broken parser promise into a crash (libFuzzer reports it; the corpus
// replay test fails).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace sextant::fuzz {

// Prints "<where>: invariant violated: <what>" and aborts.
[[noreturn]] void fail(const char* where, const std::string& what);

// A directory of this process (under /dev/shm when it exists, so the inputs stay in memory),
// created on first use and removed at exit.
[[nodiscard]] const std::filesystem::path& scratch_dir();

// Writes `size` bytes to scratch_dir() / name (replacing it) and returns the path.
std::string write_scratch(std::string_view name, const std::uint8_t* data, std::size_t size);

// True if every value is finite.
template <class It>
[[nodiscard]] bool all_finite(It first, It last) {
  for (; first != last; ++first)
    if (!std::isfinite(static_cast<double>(*first))) return false;
  return true;
}

}  // namespace sextant::fuzz

// Checks a property the code under test promises (cheap ones only).
#define SEXTANT_FUZZ_CHECK(cond, what)                                               \
  do {                                                                               \
    if (!(cond)) ::sextant::fuzz::fail(__FILE__, std::string(#cond " - ") + (what)); \
  } while (0)
