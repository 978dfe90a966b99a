#include "sextant/io/params.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace sextant::io {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Shortest text that reads back to the same double (std::to_chars round-trip guarantee).
std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

template <class T>
std::string format_int(T v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// Strings are written quoted when a reader would otherwise lose something (spaces, tabs, line
// breaks, '#', '"', emptiness). Inside quotes, \" \\ \n \r \t escape, so a value holding a
// line break stays on one line of the file.
bool needs_quotes(std::string_view s) {
  return s.empty() || s.find_first_of(" \t\r\n#\"\\") != std::string_view::npos;
}
std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
  }
  out += '"';
  return out;
}
std::string format_string(std::string_view s) {
  return needs_quotes(s) ? quote(s) : std::string(s);
}

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::kDouble:
      return "number";
    case ParamType::kInt:
      return "integer";
    case ParamType::kInt64:
    case ParamType::kSize:
      return "integer";
    case ParamType::kBool:
      return "bool";
    case ParamType::kString:
      return "string";
    case ParamType::kChannel:
      return "channel";
    case ParamType::kOptionalChannel:
      return "channel or \"\"";
    case ParamType::kChoice:
      return "word";
    case ParamType::kDoubleList:
      return "numbers";
    case ParamType::kStringList:
      return "string, repeatable";
  }
  return "?";
}

bool is_integer(ParamType t) {
  return t == ParamType::kInt || t == ParamType::kInt64 || t == ParamType::kSize;
}
bool has_range(ParamType t) {
  return t == ParamType::kDouble || is_integer(t) || t == ParamType::kDoubleList;
}

// "a|b|c"
std::string choice_list(const ParamEntry& e) {
  std::string out;
  for (const std::string& c : e.choices) {
    if (!out.empty()) out += '|';
    out += c;
  }
  return out;
}

// "<type>" in --help: the words of a choice, "n,n,n" for a list.
std::string value_form(const ParamEntry& e) {
  if (e.type == ParamType::kChoice) return choice_list(e);
  if (e.type == ParamType::kDoubleList) {
    std::string out;
    for (std::size_t i = 0; i < e.count; ++i) out += i == 0 ? "n" : ",n";
    return out;
  }
  return type_name(e.type);
}

bool valid_channel(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '/' || c == ':';
    if (!ok) return false;
  }
  return true;
}

bool is_number(std::string_view v) {
  double d = 0.0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
  return r.ec == std::errc() && r.ptr == v.data() + v.size();
}

std::optional<bool> parse_bool(std::string_view v) {
  if (v == "true" || v == "1" || v == "yes" || v == "on") return true;
  if (v == "false" || v == "0" || v == "no" || v == "off") return false;
  return std::nullopt;
}

std::string range_text(const ParamEntry& e) {
  // Built with append(): GCC 12 raises a false -Wrestrict on chains of "literal" + string.
  const bool real = e.type == ParamType::kDouble || e.type == ParamType::kDoubleList;
  std::string out = "[";
  out.append(real ? format_double(e.min) : format_int(e.imin));
  out.append(", ");
  out.append(real ? format_double(e.max) : format_int(e.imax));
  out.append("]");
  return out;
}

}  // namespace

std::string flag_name(std::string_view name) {
  std::string flag = "--" + std::string(name);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

namespace {

std::string prefix(std::string_view where) {
  return where.empty() ? std::string() : std::string(where) + ": ";
}

}  // namespace

ParamTable& ParamTable::add_entry(ParamEntry entry) {
  if (entry.min > entry.max || entry.imin > entry.imax)
    throw std::invalid_argument("parameter '" + entry.name + "': min above max");
  // Names are stored snake_case; find() reads '-' as '_', so "ticks-in" and "ticks_in" are one
  // parameter in config files and on the command line.
  std::replace(entry.name.begin(), entry.name.end(), '-', '_');
  if (find(entry.name) != nullptr)
    throw std::invalid_argument("parameter '" + entry.name + "' added twice");
  if (entry.name.empty() || entry.name.find_first_of(" \t=#\"") != std::string::npos)
    throw std::invalid_argument("invalid parameter name '" + entry.name + "'");
  entries_.push_back(std::move(entry));
  ParamEntry& e = entries_.back();
  e.default_text = value_text(e.name);
  // The default must itself be a valid value: checking it here catches tables whose
  // in-class default and declared range disagree. Strings are checked raw (default_text is
  // their quoted form); numbers through their exact round-trip text.
  std::string err;
  if (e.type == ParamType::kChannel) {
    if (!valid_channel(*static_cast<const std::string*>(e.field)))
      err = "default: parameter '" + e.name + "': '" + e.default_text + "' is not a channel name";
  } else if (e.type == ParamType::kOptionalChannel) {
    const auto& v = *static_cast<const std::string*>(e.field);
    if (!v.empty() && !valid_channel(v))
      err = "default: parameter '" + e.name + "': '" + e.default_text + "' is not a channel name";
  } else if (e.type == ParamType::kChoice) {
    for (std::size_t i = 0; i < e.choices.size() && err.empty(); ++i) {
      const std::string& w = e.choices[i];
      if (w.empty() || needs_quotes(w) || w.find_first_of("=|") != std::string::npos ||
          std::find(e.choices.begin(), e.choices.begin() + static_cast<std::ptrdiff_t>(i), w) !=
              e.choices.begin() + static_cast<std::ptrdiff_t>(i))
        err =
            "parameter '" + e.name + "': choice word '" + w + "' is empty, repeated or not a word";
    }
    if (err.empty() && (e.choices.empty() || e.get_choice() < 0))
      err = "default: parameter '" + e.name + "': the field holds none of " + choice_list(e);
  } else if (e.type != ParamType::kString && e.type != ParamType::kStringList) {
    err = set(e.name, e.default_text, "default");
  }
  if (!err.empty()) {
    entries_.pop_back();
    throw std::invalid_argument(err);
  }
  return *this;
}

namespace {
ParamEntry make_entry(std::string name, std::string doc, ParamType type, void* field) {
  ParamEntry e;
  e.name = std::move(name);
  e.doc = std::move(doc);
  e.type = type;
  e.field = field;
  return e;
}
}  // namespace

ParamTable& ParamTable::add(std::string name, std::string doc, double* field, double min,
                            double max) {
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kDouble, field);
  e.min = min;
  e.max = max;
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add(std::string name, std::string doc, int* field, int min, int max) {
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kInt, field);
  e.imin = min;
  e.imax = max;
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add(std::string name, std::string doc, std::int64_t* field,
                            std::int64_t min, std::int64_t max) {
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kInt64, field);
  e.imin = min;
  e.imax = max;
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add(std::string name, std::string doc, std::size_t* field, std::size_t min,
                            std::size_t max) {
  if (max > static_cast<std::size_t>(INT64_MAX) || min > max)
    throw std::invalid_argument("parameter '" + name +
                                "': bounds not in [0, INT64_MAX] or min > max");
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kSize, field);
  e.imin = static_cast<std::int64_t>(min);
  e.imax = static_cast<std::int64_t>(max);
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add(std::string name, std::string doc, bool* field) {
  return add_entry(make_entry(std::move(name), std::move(doc), ParamType::kBool, field));
}
ParamTable& ParamTable::add(std::string name, std::string doc, std::string* field) {
  return add_entry(make_entry(std::move(name), std::move(doc), ParamType::kString, field));
}
ParamTable& ParamTable::add_channel(std::string name, std::string doc, std::string* field) {
  return add_entry(make_entry(std::move(name), std::move(doc), ParamType::kChannel, field));
}
ParamTable& ParamTable::add_optional_channel(std::string name, std::string doc,
                                             std::string* field) {
  return add_entry(make_entry(std::move(name), std::move(doc), ParamType::kOptionalChannel, field));
}
ParamTable& ParamTable::add_list(std::string name, std::string doc, double* field,
                                 std::size_t count, double min, double max) {
  if (count == 0) throw std::invalid_argument("parameter '" + name + "': a list of 0 numbers");
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kDoubleList, field);
  e.count = count;
  e.min = min;
  e.max = max;
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add_repeated(std::string name, std::string doc,
                                     std::vector<std::string>* field) {
  if (!field->empty()) throw std::invalid_argument("parameter '" + name + "': must start empty");
  return add_entry(make_entry(std::move(name), std::move(doc), ParamType::kStringList, field));
}
ParamTable& ParamTable::add_positional_list(std::string name, std::string doc,
                                            std::vector<std::string>* field,
                                            std::size_t min_count) {
  for (const ParamEntry& e : entries_)
    if (e.positional && e.type == ParamType::kStringList)
      throw std::invalid_argument("parameter '" + name + "': a second positional list");
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kStringList, field);
  if (!field->empty()) throw std::invalid_argument("parameter '" + e.name + "': must start empty");
  e.positional = true;
  e.required = min_count > 0;
  e.count = min_count;
  return add_entry(std::move(e));
}
ParamTable& ParamTable::add_positional(std::string name, std::string doc, std::string* field,
                                       bool required) {
  // Bare arguments fill the single positionals before the list: --help lists them that way.
  for (const ParamEntry& e : entries_)
    if (e.positional && e.type == ParamType::kStringList)
      throw std::invalid_argument("parameter '" + name + "': added after the positional list");
  ParamEntry e = make_entry(std::move(name), std::move(doc), ParamType::kString, field);
  e.positional = true;
  e.required = required;
  return add_entry(std::move(e));
}

const ParamEntry* ParamTable::find(std::string_view name) const {
  const auto same = [name](const std::string& stored) {
    if (stored.size() != name.size()) return false;
    for (std::size_t i = 0; i < name.size(); ++i)
      if (stored[i] != (name[i] == '-' ? '_' : name[i])) return false;
    return true;
  };
  for (const ParamEntry& e : entries_)
    if (same(e.name)) return &e;
  return nullptr;
}

std::string ParamTable::set(std::string_view name, std::string_view value, std::string_view where,
                            std::string_view shown) {
  const ParamEntry* e = find(name);
  if (e == nullptr) return prefix(where) + "unknown parameter '" + std::string(name) + "'";
  const std::string head =
      prefix(where) + (shown.empty() ? "parameter '" + e->name + "'" : std::string(shown));
  const std::string vtext(value);
  // from_chars rejects a leading '+', which people do write ("+0.5").
  const bool numeric = e->type == ParamType::kDouble || is_integer(e->type);
  if (numeric && value.size() > 1 && value.front() == '+' && value[1] != '-')
    value.remove_prefix(1);
  switch (e->type) {
    case ParamType::kDouble: {
      double v = 0.0;
      const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
      if (value.empty() || r.ec != std::errc() || r.ptr != value.data() + value.size())
        return head + ": value '" + vtext + "' is not a number";
      if (!std::isfinite(v)) return head + ": value '" + vtext + "' is not a finite number";
      if (v < e->min || v > e->max) return head + " = " + vtext + " is outside " + range_text(*e);
      *static_cast<double*>(e->field) = v;
      return {};
    }
    case ParamType::kDoubleList: {
      // All numbers are checked before any is stored: a bad list leaves the field as it was.
      std::vector<double> got;
      std::string_view rest = value;
      while (true) {
        const auto comma = rest.find(',');
        std::string_view item = trim(rest.substr(0, comma));
        if (item.size() > 1 && item.front() == '+' && item[1] != '-') item.remove_prefix(1);
        double v = 0.0;
        const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
        if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() ||
            !std::isfinite(v))
          return head + ": value '" + vtext + "' is not " + std::to_string(e->count) +
                 " comma-separated finite numbers";
        if (v < e->min || v > e->max)
          return head + " = " + vtext + ": " + std::string(item) + " is outside " + range_text(*e);
        got.push_back(v);
        if (comma == std::string_view::npos) break;
        rest = rest.substr(comma + 1);
      }
      if (got.size() != e->count)
        return head + ": value '" + vtext + "' has " + std::to_string(got.size()) +
               " numbers, expected " + std::to_string(e->count);
      std::copy(got.begin(), got.end(), static_cast<double*>(e->field));
      return {};
    }
    case ParamType::kChoice: {
      for (std::size_t i = 0; i < e->choices.size(); ++i)
        if (e->choices[i] == value) {
          e->set_choice(static_cast<int>(i));
          return {};
        }
      return head + ": value '" + vtext + "' is not one of " + choice_list(*e);
    }
    case ParamType::kSize:
    case ParamType::kInt:
    case ParamType::kInt64: {
      std::int64_t v = 0;
      const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
      if (value.empty() || r.ec == std::errc::invalid_argument ||
          r.ptr != value.data() + value.size())
        return head + ": value '" + vtext + "' is not an integer";
      if (r.ec == std::errc::result_out_of_range || v < e->imin || v > e->imax)
        return head + " = " + vtext + " is outside " + range_text(*e);
      if (e->type == ParamType::kInt)
        *static_cast<int*>(e->field) = static_cast<int>(v);
      else if (e->type == ParamType::kSize)
        *static_cast<std::size_t*>(e->field) = static_cast<std::size_t>(v);
      else
        *static_cast<std::int64_t*>(e->field) = v;
      return {};
    }
    case ParamType::kBool: {
      const auto b = parse_bool(value);
      if (!b)
        return head + ": value '" + vtext + "' is not a bool (true/false, 1/0, yes/no, on/off)";
      *static_cast<bool*>(e->field) = *b;
      return {};
    }
    case ParamType::kString:
    case ParamType::kStringList:
      // Control bytes other than tab and line breaks have no text form in a config file (a NUL
      // would also cut --print-config's output).
      for (const char c : vtext)
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') ||
            c == '\x7f')
          return head + ": value holds a control character (byte " +
                 std::to_string(static_cast<unsigned char>(c)) + ")";
      if (e->type == ParamType::kStringList)
        static_cast<std::vector<std::string>*>(e->field)->push_back(vtext);
      else
        *static_cast<std::string*>(e->field) = vtext;
      return {};
    case ParamType::kChannel:
    case ParamType::kOptionalChannel:
      if (!(e->type == ParamType::kOptionalChannel && value.empty()) && !valid_channel(value))
        return head + ": value '" + vtext + "' is not a channel name (" +
               (e->type == ParamType::kOptionalChannel ? "\"\" for off, or " : "non-empty; ") +
               "letters, digits, '_', '-', '/', ':')";
      *static_cast<std::string*>(e->field) = vtext;
      return {};
  }
  return head + ": unsupported type";
}

std::string ParamTable::value_text(std::string_view name) const {
  const ParamEntry* e = find(name);
  if (e == nullptr) return {};
  switch (e->type) {
    case ParamType::kDouble:
      return format_double(*static_cast<const double*>(e->field));
    case ParamType::kInt:
      return format_int(*static_cast<const int*>(e->field));
    case ParamType::kInt64:
      return format_int(*static_cast<const std::int64_t*>(e->field));
    case ParamType::kSize:
      return format_int(*static_cast<const std::size_t*>(e->field));
    case ParamType::kBool:
      return *static_cast<const bool*>(e->field) ? "true" : "false";
    case ParamType::kString:
    case ParamType::kChannel:
    case ParamType::kOptionalChannel:
      return format_string(*static_cast<const std::string*>(e->field));
    case ParamType::kChoice: {
      const int i = e->get_choice();
      return i < 0 ? std::string("?") : e->choices[static_cast<std::size_t>(i)];
    }
    case ParamType::kStringList: {
      // One line: the elements, comma-separated (config_text writes one line per element).
      std::string out;
      for (const std::string& v : *static_cast<const std::vector<std::string>*>(e->field)) {
        if (!out.empty()) out += ',';
        out += format_string(v);
      }
      return out.empty() ? std::string("(none)") : out;
    }
    case ParamType::kDoubleList: {
      std::string out;
      const auto* v = static_cast<const double*>(e->field);
      for (std::size_t i = 0; i < e->count; ++i) {
        if (i > 0) out += ',';
        out += format_double(v[i]);
      }
      return out;
    }
  }
  return {};
}

std::string ParamTable::load_text(std::string_view text, std::string_view origin) {
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto eol = text.find('\n', pos);
    std::string_view line =
        text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    const std::string where = std::string(origin) + ":" + std::to_string(line_no);

    // Cut the comment: the first '#' outside double quotes.
    bool in_quotes = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\\' && in_quotes) {
        ++i;
      } else if (line[i] == '"') {
        in_quotes = !in_quotes;
      } else if (line[i] == '#' && !in_quotes) {
        line = line.substr(0, i);
        break;
      }
    }
    line = trim(line);
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string_view::npos)
      return where + ": expected 'key = value', got '" + std::string(line) + "'";
    const std::string_view key = trim(line.substr(0, eq));
    std::string_view raw = trim(line.substr(eq + 1));
    if (key.empty()) return where + ": missing parameter name before '='";
    std::string value;
    if (!raw.empty() && raw.front() == '"') {
      std::size_t i = 1;
      bool closed = false;
      for (; i < raw.size(); ++i) {
        if (raw[i] == '\\' && i + 1 < raw.size()) {
          const char c = raw[++i];
          if (c != 'n' && c != 'r' && c != 't' && c != '"' && c != '\\')
            return where + ": parameter '" + std::string(key) + "': unknown escape '\\" +
                   std::string(1, c) +
                   "' in a quoted value (\\\" \\\\ \\n \\r \\t; write \\\\ for a backslash)";
          value += c == 'n' ? '\n' : c == 'r' ? '\r' : c == 't' ? '\t' : c;
        } else if (raw[i] == '"') {
          closed = true;
          break;
        } else {
          value += raw[i];
        }
      }
      if (!closed)
        return where + ": parameter '" + std::string(key) + "': unterminated quoted value";
      if (!trim(raw.substr(i + 1)).empty())
        return where + ": parameter '" + std::string(key) + "': text after the closing quote";
    } else {
      value = std::string(raw);
    }
    // Errors name the key as the file spells it (scan-in or scan_in).
    if (std::string err = set(key, value, where, "parameter '" + std::string(key) + "'");
        !err.empty())
      return err;
  }
  return {};
}

std::string ParamTable::load_file(const std::string& path) {
  // Only a regular file of bounded size: a directory, a device (/dev/zero) or a FIFO would
  // otherwise be read as an empty or endless config.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return path + ": cannot open config file";
  if (!S_ISREG(st.st_mode)) return path + ": config file is not a regular file";
  const std::string too_large =
      path + ": config file larger than " + std::to_string(kMaxConfigFileBytes) + " bytes";
  if (static_cast<std::uint64_t>(st.st_size) > kMaxConfigFileBytes) return too_large;
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open config file";
  // Read at most one byte more than allowed (the size may change after stat()).
  std::string text(kMaxConfigFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) return path + ": read error";
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigFileBytes) return too_large;
  return load_text(text, path);
}

std::string ParamTable::help() const {
  std::string out;
  for (const ParamEntry& e : entries_) {
    out += "  ";
    if (e.positional) out += "<" + e.name + ">, ";
    out += flag_name(e.name) + "=<" + value_form(e) + ">   (config file: " + e.name + ")\n      " +
           e.doc + "\n      default: " + e.default_text;
    if (has_range(e.type)) out += ", range " + range_text(e);
    if (e.positional && e.required)
      out += e.type == ParamType::kStringList ? " (at least " + std::to_string(e.count) + ")"
                                              : std::string(" (required)");
    out += "\n";
  }
  return out;
}

std::string ParamTable::positional_usage() const {
  std::string out;
  for (const ParamEntry& e : entries_) {
    if (!e.positional) continue;
    if (!out.empty()) out += ' ';
    const std::string one = "<" + e.name + ">" +
                            (e.type == ParamType::kStringList ? std::string("...") : std::string());
    out += e.required ? one : "[" + one + "]";
  }
  return out;
}

std::string ParamTable::config_text() const {
  std::string out;
  for (const ParamEntry& e : entries_) {
    out += "# " + e.doc + " (" + value_form(e) + ", default " + e.default_text;
    if (has_range(e.type)) out += ", range " + range_text(e);
    out += ")\n";
    if (e.type == ParamType::kStringList) {
      const auto& list = *static_cast<const std::vector<std::string>*>(e.field);
      if (list.empty()) out += "# " + e.name + " = (none given)\n";
      for (const std::string& v : list) out += e.name + " = " + format_string(v) + "\n";
    } else {
      out += e.name + " = " + value_text(e.name) + "\n";
    }
  }
  return out;
}

std::string ParamTable::effective_line() const {
  std::string out;
  for (const ParamEntry& e : entries_) {
    if (!out.empty()) out += ' ';
    out += e.name + "=" + value_text(e.name);
  }
  return out;
}

CommandLine parse_command_line(ParamTable& table, int argc, const char* const* argv) {
  CommandLine cl;
  const std::string where = "command line";
  // Pass 1: --config, --help, --print-config (the file must be applied before overrides).
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--") break;  // the rest are positional arguments
    if (a == "--help" || a == "-h") {
      cl.help = true;
    } else if (a == "--print-config") {
      cl.print_config = true;
    } else if (a == "--config") {
      if (i + 1 >= argc) {
        cl.error = where + ": --config needs a file name";
        return cl;
      }
      cl.config_file = argv[++i];
    } else if (a.substr(0, 9) == "--config=") {
      cl.config_file = std::string(a.substr(9));
    }
  }
  if (cl.help) return cl;  // --help never fails because of other arguments
  if (!cl.config_file.empty()) {
    cl.error = table.load_file(cl.config_file);
    if (!cl.error.empty()) return cl;
  }
  // Pass 2: overrides, in order (a later one wins).
  // Single positionals in the order added, then the positional list (if any).
  std::vector<const ParamEntry*> positionals;
  for (const ParamEntry& e : table.entries())
    if (e.positional && e.type != ParamType::kStringList) positionals.push_back(&e);
  for (const ParamEntry& e : table.entries())
    if (e.positional && e.type == ParamType::kStringList) positionals.push_back(&e);
  // A positional the command line sets by its flag (--target=x) is not filled by a bare one.
  std::vector<bool> by_flag(positionals.size(), false);
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--") break;
    if (a.size() < 3 || a.substr(0, 2) != "--") continue;
    const std::string_view key = a.substr(
        2, a.find('=') == std::string_view::npos ? std::string_view::npos : a.find('=') - 2);
    for (std::size_t k = 0; k < positionals.size(); ++k)
      if (table.find(key) == positionals[k] && positionals[k]->type != ParamType::kStringList)
        by_flag[k] = true;
  }
  std::size_t next_positional = 0;
  bool options_ended = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (!options_ended && a == "--") {
      options_ended = true;
      continue;
    }
    if (!options_ended &&
        (a == "--print-config" || a == "--help" || a == "-h" || a.substr(0, 9) == "--config="))
      continue;
    if (!options_ended && a == "--config") {
      ++i;
      continue;
    }
    if (options_ended || a.size() < 3 || a.substr(0, 2) != "--") {
      // "-x" is a mistyped option, not a value; "-" (stdin) and "-5" are values.
      if (!options_ended && a.size() > 1 && a[0] == '-' && !is_number(a)) {
        cl.error = where + ": unknown option '" + std::string(a) + "' (see --help)";
        return cl;
      }
      // A bare argument fills the next single positional entry not set by its flag, then the
      // positional list (which takes every argument left).
      while (next_positional < positionals.size() && by_flag[next_positional]) ++next_positional;
      if (next_positional < positionals.size()) {
        const ParamEntry* p = positionals[next_positional];
        if (p->type != ParamType::kStringList) ++next_positional;
        cl.error = table.set(p->name, a, where, "<" + p->name + ">");
        if (!cl.error.empty()) return cl;
        continue;
      }
      cl.error = where + ": unexpected argument '" + std::string(a) +
                 "' (parameters are --key=value" +
                 (positionals.empty() ? ")" : "; every positional argument is already given)");
      return cl;
    }
    std::string_view typed = a.substr(2);
    std::string value;
    bool has_value = false;
    if (const auto eq = typed.find('='); eq != std::string_view::npos) {
      value = std::string(typed.substr(eq + 1));
      typed = typed.substr(0, eq);
      has_value = true;
    }
    // Flags are kebab-case (--lcm-url); find() also takes the config file's snake_case
    // (--lcm_url), so a key copied from a config file works as a flag.
    const std::string key(typed);
    const std::string shown = "--" + std::string(typed);
    const ParamEntry* e = table.find(key);
    if (e == nullptr) {
      cl.error = where + ": unknown option '" + shown + "' (see --help)";
      return cl;
    }
    if (!has_value) {
      const bool next_is_value = i + 1 < argc && std::string_view(argv[i + 1]).substr(0, 2) != "--";
      if (e->type == ParamType::kBool) {
        // A bare --flag means true; "--flag false" also works.
        if (next_is_value && parse_bool(argv[i + 1]).has_value())
          value = argv[++i];
        else
          value = "true";
      } else if (i + 1 < argc) {
        value = argv[++i];
      } else {
        cl.error = where + ": " + shown + " needs a value";
        return cl;
      }
    }
    cl.error = table.set(key, value, where, shown);
    if (!cl.error.empty()) return cl;
  }
  // --print-config shows the table without the inputs of a run.
  for (const ParamEntry* p : positionals) {
    if (cl.print_config || !p->required) continue;
    const bool missing =
        p->type == ParamType::kStringList
            ? static_cast<const std::vector<std::string>*>(p->field)->size() < p->count
            : static_cast<const std::string*>(p->field)->empty();
    if (missing) {
      cl.error = where + ": missing <" + p->name + ">" +
                 (p->type == ParamType::kStringList ? " (at least " + std::to_string(p->count) + ")"
                                                    : std::string()) +
                 " (see --help)";
      return cl;
    }
  }
  return cl;
}

void parse_command_line_or_exit(ParamTable& table, int argc, const char* const* argv,
                                std::string_view program, std::string_view about) {
  const CommandLine cl = parse_command_line(table, argc, argv);
  if (cl.help) {
    std::string out = "usage: " + std::string(program) + " [options]";
    if (const std::string pos = table.positional_usage(); !pos.empty()) out += " " + pos;
    out += "\n\n" + std::string(about) +
           "\n\noptions (--key=value or --key value; --config FILE, "
           "--print-config, --help):\n" +
           table.help();
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::exit(0);
  }
  if (!cl.error.empty()) {
    std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(program.size()), program.data(),
                 cl.error.c_str());
    std::exit(2);
  }
  if (cl.print_config) {
    const std::string text = table.config_text();
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::exit(0);
  }
}

}  // namespace sextant::io
