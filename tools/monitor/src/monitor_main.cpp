// sextant-monitor: every daemon's sextant::daemon_status_t on the status channel, one row per
// daemon, redrawn in place on a terminal; --once and --json for scripts (README.md).
#include <lcm/lcm.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <string_view>

#include "sextant/monitor/status_board.hpp"

namespace {

struct Options {
  std::string channel = "SEXTANT_STATUS";
  std::string lcm_url;  // "" = $LCM_DEFAULT_URL, else LCM's default
  bool once = false;
  bool json = false;
  bool report = false;
  double window = 2.5;       // [s] --once listens this long: two reports of a 1 Hz daemon
  double period = 0.5;       // [s] redraw period
  double stale_after = 2.5;  // [s] 1 Hz reports: stale at most 2.5 s + one period after the last
};

// utime + stime of a process on this host [s] (/proc/PID/stat fields 14, 15); NaN if unknown.
double cpu_seconds_of(int pid) {
  if (pid <= 0) return std::nan("");
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (f == nullptr) return std::nan("");
  char buf[1024];
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = '\0';
  const char* p = std::strrchr(buf, ')');  // the command name may contain spaces
  unsigned long long ut = 0, st = 0;
  if (p == nullptr ||
      std::sscanf(p + 1, " %*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &ut, &st) != 2)
    return std::nan("");
  return static_cast<double>(ut + st) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// One row per option: the table drives parsing and --help (defaults read from the fields).
struct Flag {
  const char* name;
  const char* arg;  // "" for a switch
  const char* doc;
  std::string* text = nullptr;
  double* seconds = nullptr;  // > 0
  bool* on = nullptr;
};

std::vector<Flag> flags(Options& o) {
  return {
      {"--channel", "NAME", "status channel (LCM matches it as a regular expression)", &o.channel},
      {"--lcm-url", "URL", "LCM provider (\"\" = $LCM_DEFAULT_URL, else LCM's udpm default)",
       &o.lcm_url},
      {"--once", "", "listen for --window seconds, print once, exit", nullptr, nullptr, &o.once},
      {"--json", "",
       "JSON instead of the table (without --once: one object per line every --period)", nullptr,
       nullptr, &o.json},
      {"--report", "", "with --once: one block per daemon (every channel, latency, CPU)", nullptr,
       nullptr, &o.report},
      {"--window", "S", "listening time of --once, seconds", nullptr, &o.window},
      {"--period", "S", "redraw period, seconds", nullptr, &o.period},
      {"--stale-after", "S", "seconds without a report before a daemon is stale", nullptr,
       &o.stale_after},
  };
}

std::string usage() {
  Options defaults;
  std::string u =
      "usage: sextant-monitor [options]\n"
      "  Shows the daemon_status_t reports on the status channel: one row per daemon with its\n"
      "  state, uptime, latency p50/p99 (handler, ms), input drops, steady-state allocations,\n"
      "  restarts seen (new pid or uptime going back), last error and input rates (msg/s from\n"
      "  two consecutive reports). A daemon with no report for --stale-after seconds is 'stale'.\n"
      "  On a terminal the table is redrawn in place (q or Ctrl-C quits).\noptions:\n";
  for (const auto& f : flags(defaults)) {
    std::string head = std::string("  ") + f.name + (*f.arg ? " " : "") + f.arg;
    head.resize(std::max<std::size_t>(head.size() + 1, 20), ' ');
    std::string def;
    if (f.text && !f.text->empty()) def = " (default " + *f.text + ")";
    if (f.seconds) def = " (default " + format_number(*f.seconds) + ")";
    u += head + f.doc + def + "\n";
  }
  u += "  --help            this text\n"
       "Exit status: 0 (--once: at least one daemon reported), 1 --once heard no daemon,\n"
       "  2 bad command line or LCM URL.\n";
  return u;
}

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// "" on success, else the message. Options take their value as the next word or after '='.
std::string parse_options(int argc, char** argv, Options& o) {
  const auto table = flags(o);
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage().c_str(), stdout);
      std::exit(0);
    }
    std::optional<std::string> value;
    if (const auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
      value = a.substr(eq + 1);
      a.resize(eq);
    }
    const auto f =
        std::find_if(table.begin(), table.end(), [&](const Flag& t) { return a == t.name; });
    if (f == table.end()) return "unknown argument '" + a + "' (see --help)";
    if (f->on) {
      if (value) return a + ": takes no value";
      *f->on = true;
      continue;
    }
    if (!value) {
      if (i + 1 >= argc) return a + ": missing value";
      value = argv[++i];
    }
    if (f->text) {
      *f->text = *value;
      continue;
    }
    double d = 0.0;
    auto [p, ec] = std::from_chars(value->data(), value->data() + value->size(), d);
    if (ec != std::errc() || p != value->data() + value->size() || !std::isfinite(d) || d <= 0.0)
      return a + ": expects a number of seconds > 0, got '" + *value + "'";
    *f->seconds = d;
  }
  if (o.channel.empty()) return "--channel: empty name";
  return "";
}

// Raw keys and the alternate screen while a terminal view runs; restored by the destructor.
class TerminalView {
 public:
  explicit TerminalView(bool on) : on_(on) {
    if (!on_) return;
    keys_ = ::isatty(0) && ::tcgetattr(0, &saved_) == 0;
    if (keys_) {
      termios raw = saved_;
      raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      ::tcsetattr(0, TCSANOW, &raw);
    }
    std::fputs("\x1b[?1049h\x1b[?25l", stdout);  // alternate screen, hide the cursor
    std::fflush(stdout);
  }
  ~TerminalView() {
    if (!on_) return;
    std::fputs("\x1b[?25h\x1b[?1049l", stdout);
    std::fflush(stdout);
    if (keys_) ::tcsetattr(0, TCSANOW, &saved_);
  }
  TerminalView(const TerminalView&) = delete;
  TerminalView& operator=(const TerminalView&) = delete;
  [[nodiscard]] bool keys() const { return keys_; }

  void draw(const std::string& header, const std::string& table) const {
    std::string s = "\x1b[H" + header + "\x1b[K\n";
    for (std::size_t b = 0; b < table.size();) {
      const auto e = table.find('\n', b);
      s += table.substr(b, e - b) + "\x1b[K\n";
      b = e == std::string::npos ? table.size() : e + 1;
    }
    s += "\x1b[J";
    std::fputs(s.c_str(), stdout);
    std::fflush(stdout);
  }

 private:
  bool on_;
  bool keys_ = false;
  termios saved_{};
};

std::size_t terminal_width() {
  winsize w{};
  if (::ioctl(1, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 0;
}

// Through liblcm's C API: the C++ wrapper's untyped subscription is a template whose vptr
// UBSan (-fsanitize=vptr) rejects inside liblcm's callback.
void on_status(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* board) {
  static_cast<sextant::monitor::StatusBoard*>(board)->ingest(rbuf->data, rbuf->data_size, now_s());
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (const auto err = parse_options(argc, argv, opt); !err.empty()) {
    std::fprintf(stderr, "sextant-monitor: %s\n", err.c_str());
    return 2;
  }
  lcm::LCM lcm(opt.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "sextant-monitor: --lcm-url '%s': cannot create LCM\n",
                 opt.lcm_url.c_str());
    return 2;
  }
  sextant::monitor::StatusBoard board(opt.stale_after);
  if (lcm_subscribe(lcm.getUnderlyingLCM(), opt.channel.c_str(), on_status, &board) == nullptr) {
    std::fprintf(stderr, "sextant-monitor: cannot subscribe to '%s'\n", opt.channel.c_str());
    return 2;
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  const bool tty_view = !opt.once && !opt.json && ::isatty(1);
  TerminalView view(tty_view);
  const double start = now_s();
  double next_draw = opt.once ? start + opt.window : start + opt.period;
  while (!g_stop) {
    const double t = now_s();
    if (t >= next_draw) {
      const std::size_t width = tty_view ? terminal_width() : 0;
      if (opt.once) break;
      if (opt.json) {
        std::printf("%s\n", board.json(t).c_str());
        std::fflush(stdout);
      } else if (tty_view) {
        view.draw("sextant-monitor  " + opt.channel + "  " + std::to_string(board.daemons()) +
                      " daemon(s)  q quits",
                  board.table(t, width));
      } else {
        std::printf("%s\n", board.table(t, 0).c_str());
        std::fflush(stdout);
      }
      next_draw += opt.period;
      if (next_draw < t) next_draw = t + opt.period;
    }
    pollfd fds[2] = {{lcm.getFileno(), POLLIN, 0}, {0, POLLIN, 0}};
    const nfds_t n = view.keys() ? 2 : 1;
    const int timeout_ms = static_cast<int>(std::ceil(std::max(0.0, next_draw - now_s()) * 1e3));
    if (::poll(fds, n, timeout_ms) > 0) {
      if (fds[0].revents & POLLIN) lcm.handle();
      if (n == 2 && (fds[1].revents & POLLIN)) {
        char c = 0;
        while (::read(0, &c, 1) == 1)
          if (c == 'q' || c == 'Q') g_stop = true;
      }
    }
  }
  if (!opt.once) return 0;
  const double t = now_s();
  if (opt.json)
    std::printf("%s\n", board.json(t).c_str());
  else if (opt.report)
    std::fputs(board.report(t, &cpu_seconds_of).c_str(), stdout);
  else
    std::fputs(board.table(t, 0).c_str(), stdout);
  if (board.daemons() == 0) {
    std::fprintf(stderr, "sextant-monitor: no daemon status on %s within %.1f s\n",
                 opt.channel.c_str(), opt.window);
    return 1;
  }
  return 0;
}
