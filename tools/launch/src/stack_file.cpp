#include "sextant/launch/stack_file.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace sextant::launch {
namespace fs = std::filesystem;
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Drops a '#' comment that starts a line or follows whitespace (so "a#b" in a URL survives).
std::string strip_comment(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) return s.substr(0, i);
  return s;
}

std::string known_list() {
  std::string s;
  for (const auto& k : known_daemons()) {
    if (!s.empty()) s += ", ";
    s += k.name;
  }
  return s;
}

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

const std::vector<KnownDaemon>& known_daemons() {
  static const std::vector<KnownDaemon> k = {{"mapper", "mapper"},
                                             {"localizer", "localizer"},
                                             {"icp-odometry", "icp_odometry"},
                                             {"tracker", "tracker"},
                                             {"odometry", "odometry"}};
  return k;
}

std::optional<std::vector<std::string>> split_words(const std::string& s) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '\'' || c == '"') {
      const auto end = s.find(c, i + 1);
      if (end == std::string::npos) return std::nullopt;
      w += s.substr(i + 1, end - i - 1);
      in_word = true;
      i = end;
    } else if (c == ' ' || c == '\t') {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(w);
  return words;
}

std::optional<std::string> read_stack_file(const std::string& path, StackFile& out) {
  out = StackFile{};
  out.path = path;
  std::ifstream in(path);
  if (!in) return path + ": cannot open the stack file";
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  auto relative_to_stack = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };
  std::string raw;
  int line = 0;
  StackEntry* cur = nullptr;
  while (std::getline(in, raw)) {
    ++line;
    const std::string where = path + ":" + std::to_string(line) + ": ";
    const std::string s = trim(strip_comment(raw));
    if (s.empty()) continue;
    if (s.front() == '[') {
      if (s.back() != ']') return where + "expected [daemon]";
      const std::string name = trim(s.substr(1, s.size() - 2));
      bool known = false;
      for (const auto& k : known_daemons()) known = known || name == k.name;
      if (!known) return where + "unknown daemon '" + name + "' (known: " + known_list() + ")";
      for (const auto& d : out.daemons)
        if (d.daemon == name)
          return where + "daemon '" + name + "' already listed at line " + std::to_string(d.line);
      out.daemons.push_back(StackEntry{});
      cur = &out.daemons.back();
      cur->daemon = name;
      cur->line = line;
      continue;
    }
    const auto eq = s.find('=');
    if (eq == std::string::npos) return where + "expected key = value or [daemon]";
    const std::string key = trim(s.substr(0, eq)), value = trim(s.substr(eq + 1));
    if (!cur) {
      if (key != "lcm-url")
        return where + "unknown key '" + key + "' (before any [daemon]: lcm-url)";
      out.lcm_url = value;
    } else if (key == "config") {
      if (value.empty()) return where + "config: empty file name";
      cur->config = relative_to_stack(value);
      std::error_code ec;
      if (!fs::is_regular_file(cur->config, ec))
        return where + cur->daemon + ": config file '" + cur->config + "' not found";
    } else if (key == "args") {
      auto words = split_words(value);
      if (!words) return where + "args: unterminated quote";
      cur->args = std::move(*words);
    } else if (key == "exec") {
      if (value.empty()) return where + "exec: empty path";
      cur->exec = relative_to_stack(value);
      cur->exec_line = line;
    } else {
      return where + "unknown key '" + key + "' (in a [daemon]: config, args, exec)";
    }
  }
  if (in.bad()) return path + ": read error";
  if (out.daemons.empty()) return path + ": no [daemon] section: nothing to launch";
  return std::nullopt;
}

std::string resolve_executable(const StackFile& stack, const StackEntry& e,
                               const std::string& bin_dir, const std::string& self_dir,
                               std::string& error) {
  const std::string where = stack.path + ":" + std::to_string(e.line) + ": ";
  if (!e.exec.empty()) {
    if (executable(e.exec)) return e.exec;
    error = stack.path + ":" + std::to_string(e.exec_line) + ": exec '" + e.exec +
            "' is not an executable file";
    return "";
  }
  const KnownDaemon* k = nullptr;
  for (const auto& d : known_daemons())
    if (e.daemon == d.name) k = &d;
  const std::string installed = std::string("sextant-") + e.daemon;
  std::vector<fs::path> candidates;
  if (!bin_dir.empty()) candidates.push_back(fs::path(bin_dir) / installed);
  candidates.push_back(fs::path(self_dir) / installed);
  const fs::path build = fs::path(self_dir) / ".." / ".." / "daemons" / k->build_dir;
  candidates.push_back((build / installed).lexically_normal());
  for (const auto& c : candidates)
    if (executable(c)) return c.string();
  if (const char* path = std::getenv("PATH")) {
    std::string p = path;
    for (std::size_t b = 0; b <= p.size();) {
      auto end = p.find(':', b);
      if (end == std::string::npos) end = p.size();
      const std::string d = p.substr(b, end - b);
      if (!d.empty() && executable(fs::path(d) / installed))
        return (fs::path(d) / installed).string();
      b = end + 1;
    }
  }
  error = where + "no executable for '" + e.daemon + "': looked for";
  for (const auto& c : candidates) {
    error += ' ';
    error += c.string();
  }
  error += " and " + installed + " on PATH (set exec = PATH or --bin-dir DIR)";
  return "";
}

}  // namespace sextant::launch
