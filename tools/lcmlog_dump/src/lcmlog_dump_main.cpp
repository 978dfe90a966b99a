// sextant-lcmlog-dump LOG...: every event of LCM event logs as one JSON line,
//   {"event":N,"timestamp":T,"channel":"C","type":"pose2d_t","msg":{...fields in .lcm order...}}
// decoded by the generated C++ types, chosen by the payload's fingerprint. Numbers: integers in
// decimal, float and double as %.17g of the double value ("nan", "inf", "-inf" as strings),
// boolean as true/false, byte arrays as {"size":N,"crc32":C} (zlib CRC-32). An unknown
// fingerprint or a payload that does not decode gives "type":null with "size" and "crc32" of
// the payload. The Python reader (tools/python, sextant.dump) writes the same text.
// Exit 0; 1 when any event did not decode; 2 on a bad command line or an unreadable log.
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "sextant/io/lcm_log_reader.hpp"
#include "sextant/io/params.hpp"
#include "sextant/lcm_headers.inc"  // every message type, SEXTANT_LCM_TYPES(X)

namespace {

// JSON text of one message; fields are added in .lcm order.
class Json {
 public:
  std::string text;

  void open() {
    text += '{';
    first_ = true;
  }
  void close() {
    text += '}';
    first_ = false;
  }
  void key(const char* k) {
    if (!first_) text += ',';
    first_ = false;
    str(k);
    text += ':';
  }
  void str(const std::string& s) {
    text += '"';
    for (const char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        text += '\\';
        text += c;
      } else if (u < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
        text += buf;
      } else {
        text += c;
      }
    }
    text += '"';
  }
  void num(double v) {
    if (std::isnan(v)) return str("nan");
    if (std::isinf(v)) return str(v > 0 ? "inf" : "-inf");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    text += buf;
  }
  void num(std::int64_t v) { text += std::to_string(v); }
  void boolean(bool v) { text += v ? "true" : "false"; }
  void bytes(const std::uint8_t* p, std::size_t n) {
    const auto crc = crc32(0L, p, static_cast<uInt>(n));
    text += "{\"size\":" + std::to_string(n) + ",\"crc32\":" + std::to_string(crc) + "}";
  }
  void raw(char c) { text += c; }
  void sep(bool first) {
    if (!first) text += ',';
  }

 private:
  bool first_ = true;
};

// Message fields, one overload per Sextant type (the order of lcmtypes/<type>.lcm).
template <class T>
void fields(Json& j, const T& m);

void value(Json& j, double v) { j.num(v); }
void value(Json& j, float v) { j.num(static_cast<double>(v)); }
void value(Json& j, std::int64_t v) { j.num(v); }
void value(Json& j, std::int32_t v) { j.num(static_cast<std::int64_t>(v)); }
void value(Json& j, std::int8_t v) { j.num(static_cast<std::int64_t>(v)); }
void value(Json& j, const std::string& v) { j.str(v); }
void value(Json& j, const std::vector<std::uint8_t>& v) { j.bytes(v.data(), v.size()); }
template <class T>
requires requires { T::getHash(); }
void value(Json& j, const T& m) {
  j.open();
  fields(j, m);
  j.close();
}
template <class T>
void value(Json& j, const std::vector<T>& v) {
  j.raw('[');
  for (std::size_t i = 0; i < v.size(); ++i) {
    j.sep(i == 0);
    value(j, v[i]);
  }
  j.raw(']');
}
template <class T, std::size_t N>
void value(Json& j, const T (&v)[N]) {
  j.raw('[');
  for (std::size_t i = 0; i < N; ++i) {
    j.sep(i == 0);
    value(j, v[i]);
  }
  j.raw(']');
}
template <class T>
void f(Json& j, const char* name, const T& v) {
  j.key(name);
  value(j, v);
}
// LCM `boolean` is int8_t in C++.
void b(Json& j, const char* name, std::int8_t v) {
  j.key(name);
  j.boolean(v != 0);
}

// One writer per type, generated from lcmtypes/*.lcm (cmake/lcm_wire_tables.cmake).
#include "sextant/lcm_json_fields.inc"

// Decodes `data` as T and appends its JSON; false when it does not decode completely.
template <class T>
bool dump_as(Json& j, const std::vector<std::uint8_t>& data) {
  T m;
  const int n = static_cast<int>(data.size());
  if (m.decode(data.data(), 0, n) != n) return false;
  value(j, m);
  return true;
}

struct Type {
  std::int64_t fingerprint;
  const char* name;
  bool (*dump)(Json&, const std::vector<std::uint8_t>&);
};

template <class T>
Type type(const char* name) {
  // The wire fingerprint is the big-endian getHash() (what T::decode checks).
  return {T::getHash(), name, &dump_as<T>};
}

const std::vector<Type>& types() {
#define SEXTANT_DUMP_TYPE(T) type<sextant::T>(#T),
  static const std::vector<Type> t = {SEXTANT_LCM_TYPES(SEXTANT_DUMP_TYPE)};
#undef SEXTANT_DUMP_TYPE
  return t;
}

std::int64_t fingerprint_of(const std::vector<std::uint8_t>& d) {
  std::uint64_t fp = 0;
  for (std::size_t i = 0; i < 8; ++i) fp = (fp << 8) | d[i];
  return static_cast<std::int64_t>(fp);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> logs;
  sextant::io::ParamTable params;
  params.add_positional_list("logs", "LCM event logs, dumped in order", &logs, 1);
  sextant::io::parse_command_line_or_exit(
      params, argc, argv, "sextant-lcmlog-dump",
      "Prints every event as one JSON line: event number, timestamp [us], channel, the\n"
      "Sextant type found by the payload's fingerprint and every field of the decoded\n"
      "message in .lcm order (byte arrays as size and CRC-32). Exit 1 when an event did\n"
      "not decode, 2 on a bad command line or an unreadable log.");
  bool all_decoded = true;
  std::string line;
  for (const std::string& path : logs) {
    sextant::io::LcmLogReader log;
    if (const std::string err = log.open(path); !err.empty()) {
      std::cerr << "sextant-lcmlog-dump: " << err << "\n";
      return 2;
    }
    sextant::io::LcmLogEvent e;
    for (;;) {
      const sextant::io::LcmLogStatus st = log.next(e);
      if (st == sextant::io::LcmLogStatus::kEnd) break;
      if (st == sextant::io::LcmLogStatus::kCorrupt) {
        std::cerr << "sextant-lcmlog-dump: " << log.error() << "\n";
        return 2;
      }
      Json j;
      j.open();
      j.key("event"), j.num(e.eventnum);
      j.key("timestamp"), j.num(e.timestamp);
      j.key("channel"), j.str(e.channel);
      const Type* t = nullptr;
      if (e.data.size() >= 8) {
        const std::int64_t fp = fingerprint_of(e.data);
        for (const Type& c : types()) {
          if (c.fingerprint == fp) t = &c;
        }
      }
      Json body;
      if (t != nullptr && t->dump(body, e.data)) {
        j.key("type"), j.str(t->name);
        j.key("msg");
        j.text += body.text;
      } else {
        all_decoded = false;
        j.key("type"), j.text += "null";
        j.key("size"), j.num(static_cast<std::int64_t>(e.data.size()));
        j.key("crc32"), j.num(static_cast<std::int64_t>(
                            crc32(0L, e.data.data(), static_cast<uInt>(e.data.size()))));
      }
      j.close();
      line = j.text;
      line += '\n';
      std::fwrite(line.data(), 1, line.size(), stdout);
    }
  }
  return all_decoded ? 0 : 1;
}
