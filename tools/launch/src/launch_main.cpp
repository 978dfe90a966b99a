// sextant-launch STACK.conf: starts the daemons of a stack file, restarts a crashed one with
// exponential backoff, forwards SIGINT/SIGTERM and exits when all have stopped (README.md).
//
// One thread, one loop: SIGCHLD, SIGINT, SIGTERM and SIGHUP are blocked and read from a
// signalfd; poll() wakes for them or for the next restart / stop deadline. Each child leads its
// own process group (signals are sent to the group, so a wrapper script's children get them
// too) and has PR_SET_PDEATHSIG = SIGTERM, so it stops (orderly: daemons save their state on
// SIGTERM) when the launcher dies, even by SIGKILL.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/launch/stack_file.hpp"

namespace {
using namespace sextant::launch;

struct Options {
  std::string stack;
  std::string bin_dir;
  std::string lcm_url;
  double backoff_initial = 0.5;  // [s] first restart delay; doubles per consecutive quick crash
  double backoff_max = 30.0;     // [s]
  double start_grace = 5.0;      // [s] a crash within this time of the start is a start failure
  int max_start_failures = 5;    // in a row before giving up (systemd's StartLimitBurst default)
  double stop_timeout = 20.0;    // [s] after the forwarded signal, then SIGKILL
  bool check = false;
};

// The one parameter table: parsing, --help, --print-config and --config FILE.
void add_params(sextant::io::ParamTable& p, Options& o) {
  p.add_positional("stack", "the stack file (which daemons, their configs and args, the LCM URL)",
                   &o.stack);
  p.add("bin_dir", "look for sextant-<daemon> in this folder first", &o.bin_dir);
  p.add("lcm_url", "LCM URL of every daemon (overrides the stack file's lcm-url)", &o.lcm_url);
  p.add("backoff_initial", "first restart delay [s]; doubles per consecutive quick crash",
        &o.backoff_initial, 0.0, 3600.0);
  p.add("backoff_max", "longest restart delay [s]", &o.backoff_max, 0.0, 86400.0);
  p.add("start_grace", "a crash within this many seconds of its start is a start failure [s]",
        &o.start_grace, 0.0, 3600.0);
  p.add("max_start_failures", "start failures in a row before giving up", &o.max_start_failures, 1,
        1000000);
  p.add("stop_timeout", "seconds between the forwarded signal and SIGKILL [s]", &o.stop_timeout,
        0.0, 3600.0);
  p.add("check", "read the stack file, resolve the executables, print the commands, exit",
        &o.check);
}

constexpr const char* kAbout =
    "Starts the daemons listed in the stack file (each with --config FILE and its args, all on\n"
    "the stack's LCM URL via $LCM_DEFAULT_URL), restarts one that crashes (non-zero exit or\n"
    "signal) after --backoff-initial, doubling per crash within --start-grace (a daemon that\n"
    "exits 0 is not restarted), gives up on one that fails within the start grace\n"
    "--max-start-failures times in a row and then stops the stack, forwards SIGINT/SIGTERM\n"
    "to every daemon and exits when all have stopped. One line per start, exit and restart\n"
    "on stderr.\n"
    "Exit status: 0 every daemon stopped with status 0 (or by the forwarded signal); 1 a\n"
    "daemon was given up, killed at the stop timeout or exited non-zero while stopping;\n"
    "2 bad command line or stack file (the message names file:line).";

double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

enum class State { kRunning, kWaiting, kDone, kGivenUp };

struct Child {
  const StackEntry* entry = nullptr;
  std::string exe;
  std::vector<std::string> argv;
  pid_t pid = -1;
  State state = State::kWaiting;
  double started = 0.0;
  double restart_at = 0.0;
  int quick_failures = 0;  // consecutive crashes within the start grace
  int restarts = 0;
};

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "stopped with wait status " + std::to_string(status);
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s);
  return b;
}

std::string command_line(const Child& c) {
  std::string s = c.exe;
  for (std::size_t i = 1; i < c.argv.size(); ++i) s += " " + c.argv[i];
  return s;
}

class Launcher {
 public:
  Launcher(const Options& o, const StackFile& s, std::vector<Child> children)
      : opt_(o), stack_(s), children_(std::move(children)) {}

  int run(int sigfd) {
    for (auto& c : children_) start(c);
    while (true) {
      const double t = now_s();
      if (!stopping_)
        for (auto& c : children_)
          if (c.state == State::kWaiting && c.restart_at <= t) start(c);
      if (stopping_ && t >= stop_deadline_ && !killed_) {
        for (auto& c : children_)
          if (c.state == State::kRunning) {
            std::fprintf(stderr,
                         "sextant-launch: %s (pid %d) still running %.0f s after the "
                         "signal: SIGKILL\n",
                         c.entry->daemon.c_str(), c.pid, opt_.stop_timeout);
            ::kill(-c.pid, SIGKILL);
            failed_ = true;
          }
        killed_ = true;
      }
      bool any_alive = false;
      double next = t + 60.0;
      for (const auto& c : children_) {
        if (c.state == State::kRunning) any_alive = true;
        if (c.state == State::kWaiting && !stopping_) {
          any_alive = true;
          next = std::min(next, c.restart_at);
        }
      }
      if (!any_alive) break;
      if (stopping_ && !killed_) next = std::min(next, stop_deadline_);
      const int timeout_ms = static_cast<int>(std::ceil(std::max(0.0, next - t) * 1000.0));
      pollfd p{sigfd, POLLIN, 0};
      const int r = ::poll(&p, 1, timeout_ms);
      if (r < 0 && errno != EINTR) {
        std::perror("sextant-launch: poll");
        stop(SIGTERM);
      }
      if (r > 0) read_signals(sigfd);
    }
    std::fprintf(stderr, "sextant-launch: all daemons stopped\n");
    return failed_ ? 1 : 0;
  }

 private:
  void start(Child& c) {
    std::vector<char*> argv;
    for (auto& a : c.argv) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string exec_failed = "sextant-launch: cannot execute " + c.exe + ": ";
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::fprintf(stderr, "sextant-launch: %s:%d: %s: fork failed: %s\n", stack_.path.c_str(),
                   c.entry->line, c.entry->daemon.c_str(), std::strerror(errno));
      const double delay = schedule_restart(c, now_s());
      std::fprintf(stderr, "sextant-launch: %s: restart %d in %.1f s\n", c.entry->daemon.c_str(),
                   c.restarts, delay);
      return;
    }
    if (pid == 0) {
      // Child: own process group (terminal signals reach only the launcher, which forwards
      // them), SIGTERM when the launcher dies, default signal state, stdin from /dev/null.
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) _exit(1);  // the launcher died before prctl took effect
      for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) ::signal(s, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      const int devnull = ::open("/dev/null", O_RDONLY);
      if (devnull >= 0) ::dup2(devnull, 0);
      ::execv(c.exe.c_str(), argv.data());
      const char* why = std::strerror(errno);
      [[maybe_unused]] auto n = ::write(2, exec_failed.data(), exec_failed.size());
      n = ::write(2, why, std::strlen(why));
      n = ::write(2, "\n", 1);
      _exit(127);
    }
    ::setpgid(pid, pid);  // also from the parent, so the group exists before any kill
    c.pid = pid;
    c.state = State::kRunning;
    c.started = now_s();
    if (c.restarts == 0)
      std::fprintf(stderr, "sextant-launch: start %s pid %d: %s\n", c.entry->daemon.c_str(), pid,
                   command_line(c).c_str());
    else
      std::fprintf(stderr, "sextant-launch: restart %s (restart %d) pid %d\n",
                   c.entry->daemon.c_str(), c.restarts, pid);
  }

  // Schedules the next start of `c` and returns the delay.
  double schedule_restart(Child& c, double t) {
    const double delay =
        std::min(opt_.backoff_max,
                 opt_.backoff_initial * std::ldexp(1.0, std::max(c.quick_failures, 1) - 1));
    c.state = State::kWaiting;
    c.restart_at = t + delay;
    ++c.restarts;
    return delay;
  }

  void on_exit(Child& c, int status) {
    const double t = now_s(), ran = t - c.started;
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    const std::string what = c.entry->daemon + " (pid " + std::to_string(c.pid) + ") " +
                             describe(status) + " after " + seconds(ran) + " s";
    c.pid = -1;
    if (stopping_) {
      // The forwarded signal itself is an orderly end; anything else non-zero is a failure.
      const bool by_signal = WIFSIGNALED(status) && WTERMSIG(status) == stop_signal_;
      if (!clean && !by_signal) failed_ = true;
      c.state = State::kDone;
      std::fprintf(stderr, "sextant-launch: %s\n", what.c_str());
      return;
    }
    if (clean) {
      c.state = State::kDone;
      std::fprintf(stderr, "sextant-launch: %s; not restarted\n", what.c_str());
      return;
    }
    c.quick_failures = ran < opt_.start_grace ? c.quick_failures + 1 : 0;
    if (c.quick_failures >= opt_.max_start_failures) {
      c.state = State::kGivenUp;
      failed_ = true;
      std::fprintf(stderr,
                   "sextant-launch: %s:%d: %s %s within %.1f s of its start, %d time%s in a row: "
                   "giving up; stopping the stack\n",
                   stack_.path.c_str(), c.entry->line, c.entry->daemon.c_str(),
                   describe(status).c_str(), opt_.start_grace, c.quick_failures,
                   c.quick_failures == 1 ? "" : "s");
      stop(SIGTERM);
      return;
    }
    const double delay = schedule_restart(c, t);
    std::fprintf(stderr, "sextant-launch: %s; restart %d in %.1f s\n", what.c_str(), c.restarts,
                 delay);
  }

  void stop(int signo) {
    if (stopping_) {
      // A second signal: do not wait for orderly shutdowns.
      for (auto& c : children_)
        if (c.state == State::kRunning) ::kill(-c.pid, SIGKILL);
      killed_ = true;
      return;
    }
    stopping_ = true;
    stop_signal_ = signo;
    stop_deadline_ = now_s() + opt_.stop_timeout;
    for (auto& c : children_) {
      if (c.state == State::kWaiting) c.state = State::kDone;
      if (c.state == State::kRunning) {
        std::fprintf(stderr, "sextant-launch: %s (pid %d): sending %s\n", c.entry->daemon.c_str(),
                     c.pid, sigabbrev_np(signo));
        ::kill(-c.pid, signo);
      }
    }
  }

  void read_signals(int sigfd) {
    signalfd_siginfo si{};
    while (::read(sigfd, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
      const int signo = static_cast<int>(si.ssi_signo);
      if (signo == SIGCHLD) continue;  // reaped below
      std::fprintf(stderr, "sextant-launch: %s received\n", sigabbrev_np(signo));
      stop(signo == SIGHUP ? SIGTERM : signo);
    }
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0)
      for (auto& c : children_)
        if (c.pid == pid && c.state == State::kRunning) on_exit(c, status);
  }

  const Options& opt_;
  const StackFile& stack_;
  std::vector<Child> children_;
  bool stopping_ = false, killed_ = false, failed_ = false;
  int stop_signal_ = SIGTERM;
  double stop_deadline_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  sextant::io::ParamTable params;
  add_params(params, opt);
  sextant::io::parse_command_line_or_exit(params, argc, argv, "sextant-launch", kAbout);
  StackFile stack;
  if (const auto err = read_stack_file(opt.stack, stack)) {
    std::fprintf(stderr, "sextant-launch: %s\n", err->c_str());
    return 2;
  }
  std::error_code ec;
  const std::string self_dir = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  std::vector<Child> children;
  for (const auto& e : stack.daemons) {
    Child c;
    c.entry = &e;
    std::string err;
    c.exe = resolve_executable(stack, e, opt.bin_dir, self_dir, err);
    if (c.exe.empty()) {
      std::fprintf(stderr, "sextant-launch: %s\n", err.c_str());
      return 2;
    }
    c.argv.push_back(c.exe);
    if (!e.config.empty()) {
      c.argv.push_back("--config");
      c.argv.push_back(e.config);
    }
    c.argv.insert(c.argv.end(), e.args.begin(), e.args.end());
    children.push_back(std::move(c));
  }
  const std::string url = !opt.lcm_url.empty() ? opt.lcm_url : stack.lcm_url;
  if (!url.empty()) ::setenv("LCM_DEFAULT_URL", url.c_str(), 1);
  if (opt.check) {
    const char* env_url = std::getenv("LCM_DEFAULT_URL");
    std::printf("LCM_DEFAULT_URL=%s\n", env_url ? env_url : "");
    for (const auto& c : children) std::printf("%s\n", command_line(c).c_str());
    return 0;
  }

  // An ignored signal never reaches a signalfd: a launcher started in the background of a
  // non-interactive shell inherits SIGINT ignored, and must still forward it. (SIGHUP keeps an
  // inherited SIG_IGN, as under nohup.)
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  sigset_t mask;
  sigemptyset(&mask);
  for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&mask, s);
  if (::sigprocmask(SIG_BLOCK, &mask, nullptr) != 0) return 1;
  const int sigfd = ::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
  if (sigfd < 0) {
    std::perror("sextant-launch: signalfd");
    return 1;
  }
  Launcher launcher(opt, stack, std::move(children));
  return launcher.run(sigfd);
}
