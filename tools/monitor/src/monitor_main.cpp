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

#include "sextant/io/params.hpp"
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

// The one parameter table: parsing, --help, --print-config and --config FILE.
void add_params(sextant::io::ParamTable& p, Options& o) {
  // A plain string, not a channel entry: LCM matches it as a regular expression ("SEXTANT_.*").
  p.add("channel", "status channel (LCM matches it as a regular expression)", &o.channel);
  p.add("lcm_url", "LCM provider (\"\" = $LCM_DEFAULT_URL, else LCM's udpm default)", &o.lcm_url);
  p.add("once", "listen for --window seconds, print once, exit", &o.once);
  p.add("json", "JSON instead of the table (without --once: one object per line every --period)",
        &o.json);
  p.add("report", "with --once: one block per daemon (every channel, latency, CPU)", &o.report);
  p.add("window", "listening time of --once [s]", &o.window, 0.01, 86400.0);
  p.add("period", "redraw period [s]", &o.period, 0.01, 86400.0);
  p.add("stale_after", "seconds without a report before a daemon is stale [s]", &o.stale_after,
        0.01, 86400.0);
}

constexpr const char* kAbout =
    "Shows the daemon_status_t reports on the status channel: one row per daemon with its\n"
    "state, uptime, latency p50/p99 (handler, ms), input drops, steady-state allocations,\n"
    "restarts seen (new pid or uptime going back), last error and input rates (msg/s from\n"
    "two consecutive reports). A daemon with no report for --stale-after seconds is 'stale'.\n"
    "On a terminal the table is redrawn in place (q or Ctrl-C quits).\n"
    "Exit status: 0 (--once: at least one daemon reported), 1 --once heard no daemon,\n"
    "2 bad command line or LCM URL.";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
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
  sextant::io::ParamTable params;
  add_params(params, opt);
  sextant::io::parse_command_line_or_exit(params, argc, argv, "sextant-monitor", kAbout);
  if (opt.channel.empty()) {
    std::fprintf(stderr, "sextant-monitor: command line: --channel: empty name\n");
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
