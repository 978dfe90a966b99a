#include "sextant/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

namespace sextant::map_io {

namespace {
std::string os_error(const std::filesystem::path& path, const char* what) {
  return path.string() + ": " + what + ": " + std::strerror(errno);
}
}  // namespace

std::string write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  if (path.filename().empty()) return path.string() + ": not a file name";
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  // mkstemp needs a writable template; the ".tmp" prefix keeps it next to the target.
  std::string leaf(".");
  leaf.append(path.filename().string());
  leaf.append(".tmp.XXXXXX");
  const std::string templ = (dir / leaf).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) return os_error(path, "cannot create temporary file");
  const std::string tmp(buf.data());
  auto fail = [&](const char* what) {
    std::string err = os_error(path, what);
    ::close(fd);
    ::unlink(tmp.c_str());
    return err;
  };
  // mkstemp creates mode 0600; maps are ordinary data files.
  if (::fchmod(fd, 0644) != 0) return fail("cannot set permissions");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("fsync failed");
  if (::close(fd) != 0) {
    std::string err = os_error(path, "close failed");
    ::unlink(tmp.c_str());
    return err;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string err = os_error(path, "rename failed");
    ::unlink(tmp.c_str());
    return err;
  }
  // Make the rename itself durable.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return "";
}

bool is_atomic_temp_name(std::string_view name) {
  constexpr std::string_view kTag = ".tmp.";
  constexpr std::size_t kRandom = 6;  // mkstemp's XXXXXX
  // "." + at least one character + ".tmp." + 6 alphanumerics.
  if (name.size() < 1 + 1 + kTag.size() + kRandom || name.front() != '.') return false;
  const std::string_view random = name.substr(name.size() - kRandom);
  for (char c : random)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  return name.substr(name.size() - kRandom - kTag.size(), kTag.size()) == kTag;
}

std::size_t remove_atomic_temp_files(const std::filesystem::path& dir, std::string& error) {
  error.clear();
  std::size_t removed = 0;
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) {
    error = dir.string() + ": cannot list: " + ec.message();
    return 0;
  }
  for (; it != std::filesystem::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::filesystem::directory_entry& e = *it;
    if (!is_atomic_temp_name(e.path().filename().string())) continue;
    if (e.is_symlink(ec) || !e.is_regular_file(ec)) continue;
    if (std::filesystem::remove(e.path(), ec)) {
      ++removed;
    } else if (ec && error.empty()) {
      error = e.path().string() + ": cannot remove: " + ec.message();
    }
  }
  if (ec && error.empty()) error = dir.string() + ": cannot list: " + ec.message();
  return removed;
}

std::string read_whole_file(const std::filesystem::path& path, std::string& out,
                            std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer would otherwise block; it does nothing for
  // regular files, and anything else is refused after fstat() (no stat/open race).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return path.string() + ": no such file";
    if (errno == EISDIR) return path.string() + ": is a directory";
    return os_error(path, "cannot open");
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    std::string err = os_error(path, "cannot stat");
    ::close(fd);
    return err;
  }
  auto refuse = [&](const std::string& why) {
    ::close(fd);
    return path.string() + ": " + why;
  };
  if (S_ISDIR(st.st_mode)) return refuse("is a directory");
  if (!S_ISREG(st.st_mode))
    return refuse(std::string("not a regular file (") +
                  (S_ISFIFO(st.st_mode)   ? "a FIFO"
                   : S_ISCHR(st.st_mode)  ? "a character device"
                   : S_ISBLK(st.st_mode)  ? "a block device"
                   : S_ISSOCK(st.st_mode) ? "a socket"
                                          : "not a file") +
                  ")");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes)
    return refuse("size " + std::to_string(size) + " bytes exceeds the limit of " +
                  std::to_string(max_bytes) + " bytes");
  std::string bytes;
  bytes.resize(static_cast<std::size_t>(size));
  std::size_t done = 0;
  // Read to EOF, not just st_size: a file that grows while read is read to the bound, no further.
  // The buffer holds st_size bytes; EOF is confirmed with a small probe on the stack, and only a
  // file that really grew makes the buffer grow.
  char probe[4096];
  while (true) {
    const bool in_buffer = done < bytes.size();
    const ssize_t n = in_buffer ? ::read(fd, bytes.data() + done, bytes.size() - done)
                                : ::read(fd, probe, sizeof probe);
    if (n < 0) {
      if (errno == EINTR) continue;
      return refuse(std::string("read failed: ") + std::strerror(errno));
    }
    if (n == 0) break;
    const auto got = static_cast<std::size_t>(n);
    if (!in_buffer) {
      if (done + got > max_bytes) {
        ::close(fd);
        return path.string() + ": grew past the limit of " + std::to_string(max_bytes) +
               " bytes while being read";
      }
      bytes.append(probe, got);
    }
    done += got;
  }
  ::close(fd);
  bytes.resize(done);
  out = std::move(bytes);
  return "";
}

}  // namespace sextant::map_io
