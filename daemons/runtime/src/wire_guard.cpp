// Structural walk of an LCM payload against a layout (see wire_guard.hpp for the language).
#include "sextant/runtime/wire_guard.hpp"

#include <cstdint>
#include <cstring>

namespace sextant::runtime {
namespace {

class Walker {
 public:
  Walker(const std::uint8_t* data, long size) : data_(data), size_(size) {}

  // Walks every field of `layout`; false on the first violation.
  bool sequence(std::string_view layout) {
    std::size_t i = 0;
    while (i < layout.size()) {
      if (layout[i] == ' ') {
        ++i;
        continue;
      }
      // A token ends at a space outside braces.
      std::size_t j = i;
      int depth = 0;
      while (j < layout.size() && (depth > 0 || layout[j] != ' ')) {
        if (layout[j] == '{') ++depth;
        if (layout[j] == '}') --depth;
        ++j;
      }
      if (depth != 0 || !field(layout.substr(i, j - i))) return false;
      i = j;
    }
    return true;
  }

  [[nodiscard]] long position() const { return pos_; }
  void skip(long n) { pos_ += n; }

 private:
  [[nodiscard]] long remaining() const { return size_ - pos_; }

  bool field(std::string_view tok) {
    std::string_view body;  // nested struct body, if any
    std::string_view base;
    std::size_t rest = 0;
    if (tok.front() == '{') {
      const auto close = tok.rfind('}');
      if (close == std::string_view::npos) return false;
      body = tok.substr(1, close - 1);
      rest = close + 1;
    } else {
      rest = tok.find_first_of("[:");
      if (rest == std::string_view::npos) rest = tok.size();
      base = tok.substr(0, rest);
    }
    std::string_view reg_name;
    if (rest < tok.size() && tok[rest] == ':') {
      reg_name = tok.substr(rest + 1);
      rest = tok.size();
      if (base != "i32" || reg_name.empty()) return false;
    }
    // Element count: the product of the dimensions, each a literal or a remembered count.
    long count = 1;
    while (rest < tok.size()) {
      if (tok[rest] != '[') return false;
      const auto close = tok.find(']', rest);
      if (close == std::string_view::npos) return false;
      const std::string_view dim = tok.substr(rest + 1, close - rest - 1);
      long n = 0;
      if (!dimension(dim, n)) return false;
      // Every element takes at least one byte: a count above the bytes left is garbage (this
      // also keeps the product and the walk bounded by the payload size).
      if (n > remaining()) return false;
      count *= n;
      if (count > remaining()) return false;
      rest = close + 1;
    }
    if (!body.empty()) {
      for (long k = 0; k < count; ++k)
        if (!sequence(body)) return false;
      return true;
    }
    if (base == "str") {
      for (long k = 0; k < count; ++k) {
        std::int32_t len = 0;
        if (!read_i32(len)) return false;
        // Length includes the terminating NUL: >= 1 (lcm-gen decodes len - 1 bytes).
        if (len < 1 || len > remaining()) return false;
        // Exactly one NUL, the last byte: lcm-gen's encode() writes strlen() bytes, so a string
        // holding a NUL would re-encode shorter than getEncodedSize() (a daemon republishing it
        // would send a garbled message).
        if (std::memchr(data_ + pos_, 0, static_cast<std::size_t>(len)) != data_ + pos_ + len - 1)
          return false;
        pos_ += len;
      }
      return true;
    }
    long elem = 0;
    if (base == "i8" || base == "bool" || base == "byte")
      elem = 1;
    else if (base == "i16")
      elem = 2;
    else if (base == "i32" || base == "f32")
      elem = 4;
    else if (base == "i64" || base == "f64")
      elem = 8;
    else
      return false;
    if (!reg_name.empty()) {
      std::int32_t v = 0;
      if (!read_i32(v)) return false;
      if (v < 0 || nregs_ == kMaxRegs) return false;
      regs_[nregs_++] = {reg_name, v};
      return true;
    }
    if (count > remaining() / elem) return false;
    pos_ += count * elem;
    return true;
  }

  bool dimension(std::string_view dim, long& n) const {
    if (dim.empty()) return false;
    if (dim.front() >= '0' && dim.front() <= '9') {
      n = 0;
      for (char c : dim) {
        if (c < '0' || c > '9') return false;
        n = n * 10 + (c - '0');
        if (n > (1L << 31)) return false;
      }
      return true;
    }
    for (int r = nregs_ - 1; r >= 0; --r)
      if (regs_[r].name == dim) {
        n = regs_[r].value;
        return true;
      }
    return false;  // a count used before it was read: a malformed layout
  }

  bool read_i32(std::int32_t& v) {
    if (remaining() < 4) return false;
    const std::uint8_t* b = data_ + pos_;
    v = static_cast<std::int32_t>((std::uint32_t(b[0]) << 24) | (std::uint32_t(b[1]) << 16) |
                                  (std::uint32_t(b[2]) << 8) | std::uint32_t(b[3]));
    pos_ += 4;
    return true;
  }

  struct Reg {
    std::string_view name;
    long value;
  };
  static constexpr int kMaxRegs = 16;
  const std::uint8_t* data_;
  long size_;
  long pos_ = 0;
  Reg regs_[kMaxRegs]{};
  int nregs_ = 0;
};

}  // namespace

long wire_walk(std::string_view layout, const void* data, long size) noexcept {
  if (data == nullptr || size < 8) return -1;
  Walker w(static_cast<const std::uint8_t*>(data), size);
  w.skip(8);  // fingerprint: checked by the generated decode()
  if (!w.sequence(layout)) return -1;
  return w.position();
}

}  // namespace sextant::runtime
