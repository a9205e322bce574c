#include "probecal/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <string_view>
#include <vector>

namespace probecal {
namespace {

std::string ErrnoMessage(const std::string& what, const std::string& path,
                         int error) {
  return what + " '" + path + "': " + std::strerror(error);
}

// The test hook (atomic_file.h): stop this process if the environment names
// this target, or ends in '*' and the target's name begins with the rest.
bool StopRequested(const std::string& base) {
  const char* value = std::getenv(kStopMidWriteEnv);
  if (value == nullptr || *value == '\0') return false;
  const std::string_view pattern(value);
  if (pattern.back() == '*') {
    return std::string_view(base).substr(0, pattern.size() - 1) ==
           pattern.substr(0, pattern.size() - 1);
  }
  return base == pattern;
}

void StopForTest(bool requested) {
  if (requested) ::raise(SIGSTOP);
}

// Permissions, content and sync of a fresh temporary; 0 or an errno value,
// `*what` saying which step failed.
int FillAndSync(int fd, mode_t mode, std::string_view content, bool stop,
                const char** what) {
  if (::fchmod(fd, mode) != 0) {
    *what = "cannot set permissions of";
    return errno;
  }
  const char* data = content.data();
  std::size_t remaining = content.size();
  std::size_t until_stop = stop ? content.size() / 2 : content.size() + 1;
  while (true) {
    if (until_stop == 0) {
      StopForTest(true);  // half the content written
      until_stop = content.size() + 1;
    }
    if (remaining == 0) break;
    const ssize_t n = ::write(fd, data, std::min(remaining, until_stop));
    if (n < 0) {
      if (errno == EINTR) continue;
      *what = "cannot write";
      return errno;
    }
    data += n;
    remaining -= static_cast<std::size_t>(n);
    until_stop -= static_cast<std::size_t>(n);
  }
  // Without fsync the rename could reach the disk before the data, and a
  // power cut would leave an empty or truncated target.
  if (::fsync(fd) != 0) {
    *what = "cannot sync";
    return errno;
  }
  StopForTest(stop);  // all written and synced, not yet renamed
  return 0;
}

// Six characters for a temporary's name, different per call and process.
std::string RandomSuffix() {
  static std::atomic<std::uint64_t> counter{0};
  struct timespec now {};
  ::clock_gettime(CLOCK_REALTIME, &now);
  std::uint64_t x = (static_cast<std::uint64_t>(now.tv_sec) << 30) ^
                    static_cast<std::uint64_t>(now.tv_nsec) ^
                    (static_cast<std::uint64_t>(::getpid()) << 42) ^
                    (counter.fetch_add(1) * 0x9e3779b97f4a7c15ull);
  // splitmix64's finaliser: every input bit moves every output bit.
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  static constexpr char kChars[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::string suffix(6, 'A');
  for (char& c : suffix) {
    c = kChars[x % 62];
    x /= 62;
  }
  return suffix;
}

// Renames the named temporary over the target and syncs the directory.
Status Replace(const std::string& temp_path, const std::string& path,
               const std::string& dir) {
  if (::rename(temp_path.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp_path.c_str());
    return Status::IoError(ErrnoMessage("cannot replace", path, error));
  }
  // Make the rename itself durable. Best effort: the target already holds the
  // complete new content, and some file systems refuse to sync a directory.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return Status::Ok();
}

enum class Unnamed { kDone, kUnavailable };

// The Linux path: write an unnamed O_TMPFILE, name it only once complete.
// kUnavailable (nothing written, nothing left) when the kernel, the file
// system or a missing /proc cannot do it: the caller falls back.
Unnamed WriteUnnamed(const std::string& path, const std::string& dir,
                     const std::string& temp_prefix, mode_t mode,
                     std::string_view content, bool stop, Status* status) {
#if defined(O_TMPFILE)
  const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
  if (fd < 0) return Unnamed::kUnavailable;
  const char* what = "";
  const int error = FillAndSync(fd, mode, content, stop, &what);
  if (error != 0) {
    ::close(fd);  // the kernel discards the unnamed file
    *status = Status::IoError(
        ErrnoMessage(what, dir + "/(unnamed temporary)", error) +
        " (while writing '" + path + "')");
    return Unnamed::kDone;
  }
  const std::string proc_path = "/proc/self/fd/" + std::to_string(fd);
  std::string temp_path;
  int link_error = EEXIST;
  for (int attempt = 0; attempt < 100 && link_error == EEXIST; ++attempt) {
    temp_path = temp_prefix + RandomSuffix();
    link_error = ::linkat(AT_FDCWD, proc_path.c_str(), AT_FDCWD,
                          temp_path.c_str(), AT_SYMLINK_FOLLOW) == 0
                     ? 0
                     : errno;
  }
  ::close(fd);  // synced above; a close error cannot lose the data now
  if (link_error != 0) {
    // No /proc (ENOENT), or a file system that cannot link it: start over
    // with a named temporary.
    return Unnamed::kUnavailable;
  }
  *status = Replace(temp_path, path, dir);
  return Unnamed::kDone;
#else
  (void)path, (void)dir, (void)temp_prefix, (void)mode, (void)content,
      (void)stop, (void)status;
  return Unnamed::kUnavailable;
#endif
}

// The portable path: a named temporary from mkstemp.
Status WriteNamed(const std::string& path, const std::string& dir,
                  const std::string& temp_prefix, mode_t mode,
                  std::string_view content, bool stop) {
  std::string temp_path = temp_prefix + "XXXXXX";
  std::vector<char> temp_buffer(temp_path.begin(), temp_path.end());
  temp_buffer.push_back('\0');
  const int fd = ::mkstemp(temp_buffer.data());
  if (fd < 0) {
    return Status::IoError(ErrnoMessage(
        "cannot create a temporary file in directory", dir, errno));
  }
  temp_path.assign(temp_buffer.data());
  const char* what = "";
  int error = FillAndSync(fd, mode, content, stop, &what);
  // No retry on EINTR: Linux releases the descriptor even then.
  if (::close(fd) != 0 && error == 0) {
    what = "cannot close";
    error = errno;
  }
  if (error != 0) {
    ::unlink(temp_path.c_str());
    return Status::IoError(ErrnoMessage(what, temp_path, error) +
                           " (while writing '" + path + "')");
  }
  return Replace(temp_path, path, dir);
}

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view content) {
  const std::string::size_type slash = path.rfind('/');
  const std::string base =
      slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty() || base == "." || base == "..") {
    return Status::IoError("cannot write '" + path + "': not a file path");
  }
  // The temporary must live in the target's directory: rename() is atomic
  // only within one file system.
  const std::string dir =
      slash == std::string::npos
          ? std::string(".")
          : (slash == 0 ? std::string("/") : path.substr(0, slash));
  const std::string temp_prefix =
      (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) +
      "." + base + kAtomicTempMarker;
  // A replaced file keeps its mode, a new one gets the usual 0644 so that
  // other tools (and users) can read the data (mkstemp and the unnamed file
  // start at 0600).
  struct stat target_stat {};
  const mode_t mode = ::stat(path.c_str(), &target_stat) == 0
                          ? (target_stat.st_mode & 07777)
                          : static_cast<mode_t>(0644);
  const bool stop = StopRequested(base);
  Status status;
  if (WriteUnnamed(path, dir, temp_prefix, mode, content, stop, &status) ==
      Unnamed::kDone) {
    return status;
  }
  return WriteNamed(path, dir, temp_prefix, mode, content, stop);
}

Status ReadFile(const std::string& path, std::string* content) {
  if (content == nullptr) {
    return Status::InvalidArgument("ReadFile: content is null");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(ErrnoMessage("cannot open", path, errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    return Status::IoError(ErrnoMessage("cannot stat", path, error));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Status::IoError("cannot read '" + path + "': is a directory");
  }

  // One allocation of the file's size, then read until EOF: the size is only
  // a hint (pipes and /proc files report 0, a file may grow meanwhile).
  std::string buffer;
  std::size_t capacity =
      S_ISREG(st.st_mode) && st.st_size > 0
          ? static_cast<std::size_t>(st.st_size) + 1  // +1 to see EOF at once.
          : 65536;
  buffer.resize(capacity);
  std::size_t used = 0;
  while (true) {
    if (used == buffer.size()) buffer.resize(buffer.size() * 2);
    const ssize_t n = ::read(fd, buffer.data() + used, buffer.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return Status::IoError(ErrnoMessage("cannot read", path, error));
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  ::close(fd);
  buffer.resize(used);
  content->swap(buffer);
  return Status::Ok();
}

}  // namespace probecal
