#pragma once
// One parameter table per executable (daemon or tool): {name, doc, default, min, max} entries
// bound to the fields of a plain config struct. The same table drives the config file parser,
// the command-line overrides, --help, --print-config and the "effective config" line a daemon
// prints at start. LCM-free: daemons (through sextant::runtime::Daemon) and tools use it alike.
//
// The default of an entry is the value its field holds when it is added, so the config
// struct's in-class initialisers stay the one place where defaults are written.
//
// Sources, lowest precedence first: defaults < config file (--config FILE) < command line
// (--key=value or --key value; bare arguments fill the positional entries in the order they
// were added, see add_positional). Names are snake_case (`lcm_url`) in config files and
// kebab-case on the command line (`--lcm-url`, the style of every Sextant executable; the
// snake_case spelling is accepted there too). Every value is checked (type, range, channel
// syntax) when it is set, so an error always names where it came from, as the user wrote it:
//   mapper.conf:12: unknown parameter 'resolutoin'
//   mapper.conf:3: parameter 'resolution': value 'abc' is not a number
//   command line: --resolution = 5 is outside [0.01, 1]
//   command line: unknown option '--resolutoin' (see --help)
//
// Config file syntax: one `key = value` per line; `#` starts a comment (outside double quotes);
// blank lines ignored; a value may be double-quoted to keep spaces or '#'
// (`frame = "laser front"`; inside quotes \" \\ \n \r \t are escapes). Booleans:
// true/false, 1/0, yes/no, on/off. On the command line a bare `--flag` sets a bool to true.
//
// The table stores raw pointers to the bound fields: the config struct must outlive the table
// (declare it first). Not thread-safe; used once at start-up.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sextant::io {

enum class ParamType {
  kDouble,
  kInt,
  kInt64,
  kSize,  // std::size_t
  kBool,
  kString,
  kChannel,          // an LCM channel name
  kOptionalChannel,  // an LCM channel name or "" (the input or output is off)
  kChoice,           // one word of a fixed list, bound to an enum (or any copyable) field
  kDoubleList,       // a fixed number of comma-separated numbers ("0.1,0.1,0.1,0.1")
  kStringList,       // std::vector<std::string>: every occurrence appends one value
};

// One entry of the table. Ranges are inclusive; for bool/string/channel/choice they are unused.
struct ParamEntry {
  std::string name;
  std::string doc;
  ParamType type = ParamType::kDouble;
  // double / int / int64_t / size_t / bool / std::string / double[count] /
  // std::vector<std::string>
  void* field = nullptr;
  double min = 0.0;       // inclusive lower bound (kDouble, each value of kDoubleList)
  double max = 0.0;       // inclusive upper bound (kDouble, each value of kDoubleList)
  std::int64_t imin = 0;  // inclusive lower bound (kInt, kInt64, kSize)
  std::int64_t imax = 0;  // inclusive upper bound (kInt, kInt64, kSize)
  std::size_t count = 0;  // kDoubleList: how many numbers; positional kStringList: at least
  // kChoice: the accepted words; get_choice() is the index of the field's value (-1 if it holds
  // none of them), set_choice(i) stores the value of word i.
  std::vector<std::string> choices;
  std::function<int()> get_choice;
  std::function<void(int)> set_choice;
  bool positional = false;   // also set by a bare command-line argument (add_positional)
  bool required = false;     // positional: the command line must give it
  std::string default_text;  // the default, formatted as the config file would hold it
};

class ParamTable {
 public:
  // Numeric entries: the field's current value is the default and must lie in [min, max]
  // (a table whose default is out of range is a programming error: std::invalid_argument).
  // Adding a name twice is also std::invalid_argument.
  ParamTable& add(std::string name, std::string doc, double* field, double min, double max);
  ParamTable& add(std::string name, std::string doc, int* field, int min, int max);
  ParamTable& add(std::string name, std::string doc, std::int64_t* field, std::int64_t min,
                  std::int64_t max);
  // A count or capacity; `max` must be <= INT64_MAX.
  ParamTable& add(std::string name, std::string doc, std::size_t* field, std::size_t min,
                  std::size_t max);
  ParamTable& add(std::string name, std::string doc, bool* field);
  // A free-form string (file path, URL, frame name). May be empty.
  ParamTable& add(std::string name, std::string doc, std::string* field);
  // An LCM channel name: non-empty; only letters, digits, '_', '-', '/', ':' (LCM subscribes
  // by regex, and these characters match themselves, so live and lockstep agree).
  ParamTable& add_channel(std::string name, std::string doc, std::string* field);
  // A channel name as above, or "" for "off" (an optional input or output).
  ParamTable& add_optional_channel(std::string name, std::string doc, std::string* field);
  // One of a fixed list of words, each bound to a value of the field's type (an enum class
  // usually): add_choice("method", "...", &cfg.method, {{"point", kPoint}, {"plane", kPlane}}).
  // The field's current value must be one of the listed values (else std::invalid_argument).
  template <class T>
  ParamTable& add_choice(std::string name, std::string doc, T* field,
                         std::vector<std::pair<std::string, T>> choices);
  // `count` numbers written "a,b,c", each in [min, max], stored in field[0..count).
  ParamTable& add_list(std::string name, std::string doc, double* field, std::size_t count,
                       double min, double max);
  // A string the command line may also give as a bare argument: the first bare argument fills
  // the first positional entry added, and so on. `required`: parse_command_line fails when it
  // is still empty after the command line. --help shows it as <name>.
  ParamTable& add_positional(std::string name, std::string doc, std::string* field,
                             bool required = true);
  // A value that may be given more than once (--ignore A --ignore B; in a config file one
  // `ignore = A` line each): every occurrence appends one element, so the config file's and
  // the command line's add up. The field must start empty.
  ParamTable& add_repeated(std::string name, std::string doc, std::vector<std::string>* field);
  // The bare arguments left after the single positional entries ("LOG..."), at least
  // `min_count` of them; at most one such entry, added after the single positionals (adding a
  // single positional after it is std::invalid_argument).
  ParamTable& add_positional_list(std::string name, std::string doc,
                                  std::vector<std::string>* field, std::size_t min_count);

  // Sets one parameter from its text form. `where` names the source for the error message
  // ("file.conf:3" or "command line"). Returns "" on success, else the full error message.
  // `shown`, when given, replaces "parameter '<name>'" in the message (the flag as typed).
  [[nodiscard]] std::string set(std::string_view name, std::string_view value,
                                std::string_view where, std::string_view shown = {});

  // Largest config file accepted [bytes].
  static constexpr std::uint64_t kMaxConfigFileBytes = 1 << 20;
  // Parses a config file. Returns "" or the first error ("path:line: ..."; an unreadable file
  // gives "path: cannot open config file"; a directory, device or FIFO "path: config file is
  // not a regular file"; a file over kMaxConfigFileBytes "path: config file larger than ...").
  [[nodiscard]] std::string load_file(const std::string& path);
  // Parses config text as if it came from a file called `origin` (used by load_file and tests).
  [[nodiscard]] std::string load_text(std::string_view text, std::string_view origin);

  // --help body: one block per entry with name, type, doc, default and range.
  [[nodiscard]] std::string help() const;
  // "<a> <b> [<c>]": the positional entries, for a usage line.
  [[nodiscard]] std::string positional_usage() const;
  // The current values as a config file (`# doc` comment + `key = value` per entry; one line
  // per element of a repeated entry, a comment when it is empty) that load_file() reads back
  // to the same values.
  [[nodiscard]] std::string config_text() const;
  // "key=value key=value ..." on one line (strings quoted when empty or containing spaces).
  [[nodiscard]] std::string effective_line() const;

  // Current value of an entry in config-file form ("" if the name is unknown); a repeated
  // entry's elements joined by commas, for display only.
  [[nodiscard]] std::string value_text(std::string_view name) const;
  [[nodiscard]] const ParamEntry* find(std::string_view name) const;
  [[nodiscard]] const std::vector<ParamEntry>& entries() const { return entries_; }

 private:
  ParamTable& add_entry(ParamEntry entry);
  std::vector<ParamEntry> entries_;
};

// The command-line flag of a parameter: "lcm_url" -> "--lcm-url".
[[nodiscard]] std::string flag_name(std::string_view name);

// Result of parsing a command line against a table.
struct CommandLine {
  bool help = false;          // --help / -h seen
  bool print_config = false;  // --print-config seen
  std::string config_file;    // --config FILE (or --config=FILE); "" if none
  std::string error;          // "" on success, else the message (names file/line or "command line")
};

// Applies `--config FILE` first, then every `--key=value` / `--key value` override and every
// bare (positional) argument in order. Stops at the first error; a required positional that
// is still empty at the end is an error too (unless --print-config was given). Bare arguments
// fill the positional entries that the command line does not set by their flag; "-x" is an
// unknown option (a lone "-" and numbers are values); after "--" every argument is bare. A bool
// flag takes the next word as its value when it reads as a bool ("--quiet 0"). --help and
// --print-config are only recorded; the caller acts on them.
[[nodiscard]] CommandLine parse_command_line(ParamTable& table, int argc, const char* const* argv);

// The front end of a tool: parse_command_line, then on --help print
// "usage: PROGRAM [options] <positionals>", `about` and "options (...):" + help() on stdout and
// exit 0; on --print-config print config_text() and exit 0; on an error print
// "PROGRAM: <error>" on stderr and exit 2. Returns only when the command line was applied.
void parse_command_line_or_exit(ParamTable& table, int argc, const char* const* argv,
                                std::string_view program, std::string_view about);

template <class T>
ParamTable& ParamTable::add_choice(std::string name, std::string doc, T* field,
                                   std::vector<std::pair<std::string, T>> choices) {
  ParamEntry e;
  e.name = std::move(name);
  e.doc = std::move(doc);
  e.type = ParamType::kChoice;
  e.field = field;
  std::vector<T> values;
  for (auto& [word, value] : choices) {
    e.choices.push_back(word);
    values.push_back(value);
  }
  e.get_choice = [field, values] {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (values[i] == *field) return static_cast<int>(i);
    return -1;
  };
  e.set_choice = [field, values](int i) { *field = values[static_cast<std::size_t>(i)]; };
  return add_entry(std::move(e));
}

}  // namespace sextant::io
