#pragma once
// A sextant-launch stack file: which daemons to run, each one's config file and extra arguments,
// and the LCM URL they share. Format (README.md):
//
//   lcm-url = udpm://239.255.76.67:7667?ttl=0   # optional; else the launcher's environment
//   [mapper]                                    # one section per daemon, each at most once
//   config = mapper.conf                        # optional; relative to the stack file's folder
//   args = --scan_in LIDAR_FRONT --pose_in POSE_ESTIMATE   # optional; quotes group words
//   exec = ../build/daemons/mapper/sextant-mapper       # optional; else resolved by name
//
// Every error names the stack file and line ("stack.conf:3: unknown daemon 'mapr' ...").
#include <optional>
#include <string>
#include <vector>

namespace sextant::launch {

// The daemons a stack may name, with where the build tree puts them.
struct KnownDaemon {
  const char* name;       // as written in the stack file, e.g. "icp-odometry"
  const char* build_dir;  // folder under <build>/daemons, e.g. "icp_odometry"
};
const std::vector<KnownDaemon>& known_daemons();

struct StackEntry {
  std::string daemon;  // a KnownDaemon name
  int line = 0;        // line of the [daemon] header
  std::string config;  // absolute or relative to the working directory; "" = none
  std::vector<std::string> args;
  std::string exec;  // "" = resolve by name
  int exec_line = 0;
};

struct StackFile {
  std::string path;
  std::string lcm_url;  // "" = keep $LCM_DEFAULT_URL / LCM's default
  std::vector<StackEntry> daemons;
};

// Reads and checks `path` (syntax, known daemons, config files exist). nullopt on success,
// else one error line "path:line: ...".
[[nodiscard]] std::optional<std::string> read_stack_file(const std::string& path, StackFile& out);

// Splits an args value into words: whitespace separates, '...' and "..." group (no escapes).
// nullopt for an unterminated quote.
[[nodiscard]] std::optional<std::vector<std::string>> split_words(const std::string& s);

// The executable of `e`: its exec key, else sextant-<daemon> in bin_dir (if given), next to the
// launcher (self_dir), in the build tree (self_dir/../../daemons/<build_dir>/sextant-<daemon>),
// then on PATH. Returns the path, or an error "path:line: ..." listing where it looked.
[[nodiscard]] std::string resolve_executable(const StackFile& stack, const StackEntry& e,
                                             const std::string& bin_dir,
                                             const std::string& self_dir, std::string& error);

}  // namespace sextant::launch
