#pragma once
// Runs an executable as a child process for tests: stdin and stdout from/to /dev/null, stderr
// captured, optional address-space limit, bounded wait (SIGKILL after the timeout).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace sextant::testing {

struct ChildExit {
  bool exited = false;  // false: killed by a signal (a crash) or by the timeout (a hang)
  int code = -1;        // exit code when `exited`
  std::string err;      // everything the child wrote to stderr
};

struct ChildOptions {
  std::uint64_t address_space_bytes = 0;  // RLIMIT_AS of the child; 0 = unchanged
  int timeout_s = 60;
};

// Starts argv (argv[0] the executable's path) with stdin and stdout on /dev/null and stderr
// into `err_path`, under an address-space limit when `address_space_bytes` > 0; returns the pid
// without waiting (for tests that kill the child at a chosen moment).
inline pid_t spawn_child_process(const std::vector<std::string>& argv, const std::string& err_path,
                                 std::uint64_t address_space_bytes = 0) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fe = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fo = open("/dev/null", O_WRONLY);
    const int fi = open("/dev/null", O_RDONLY);
    dup2(fe, 2);
    dup2(fo, 1);
    dup2(fi, 0);
    if (address_space_bytes > 0) {
      const rlimit lim{static_cast<rlim_t>(address_space_bytes),
                       static_cast<rlim_t>(address_space_bytes)};
      setrlimit(RLIMIT_AS, &lim);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

// argv[0] is the executable's path; stderr goes to `err_path` (and into the result).
inline ChildExit run_child_process(const std::vector<std::string>& argv,
                                   const std::string& err_path, const ChildOptions& opt = {}) {
  const pid_t pid = spawn_child_process(argv, err_path, opt.address_space_bytes);
  int status = 0;
  const auto start = std::chrono::steady_clock::now();
  bool timed_out = false;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(opt.timeout_s)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ChildExit r;
  r.exited = !timed_out && WIFEXITED(status);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_path, std::ios::binary);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

}  // namespace sextant::testing
