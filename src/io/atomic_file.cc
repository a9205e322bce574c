#include "probecal/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace probecal {
namespace {

std::string ErrnoMessage(const std::string& what, const std::string& path,
                         int error) {
  return what + " '" + path + "': " + std::strerror(error);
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
  std::string temp_path =
      (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) +
      "." + base + ".tmp.XXXXXX";
  std::vector<char> temp_buffer(temp_path.begin(), temp_path.end());
  temp_buffer.push_back('\0');

  const int fd = ::mkstemp(temp_buffer.data());
  if (fd < 0) {
    return Status::IoError(ErrnoMessage(
        "cannot create a temporary file in directory", dir, errno));
  }
  temp_path.assign(temp_buffer.data());

  // Every failure from here on removes the temporary.
  auto fail = [&](const std::string& what, int error) {
    ::unlink(temp_path.c_str());
    return Status::IoError(ErrnoMessage(what, temp_path, error) +
                           " (while writing '" + path + "')");
  };

  // mkstemp creates mode 0600; a replaced file keeps its mode, a new one gets
  // the usual 0644 so that other tools (and users) can read the data.
  struct stat target_stat;
  const mode_t mode = ::stat(path.c_str(), &target_stat) == 0
                          ? (target_stat.st_mode & 07777)
                          : static_cast<mode_t>(0644);
  if (::fchmod(fd, mode) != 0) {
    const int error = errno;
    ::close(fd);
    return fail("cannot set permissions of", error);
  }

  const char* data = content.data();
  std::size_t remaining = content.size();
  while (remaining > 0) {
    const ssize_t n = ::write(fd, data, remaining);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return fail("cannot write", error);
    }
    data += n;
    remaining -= static_cast<std::size_t>(n);
  }
  // Without fsync the rename could reach the disk before the data, and a
  // power cut would leave an empty or truncated target.
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    return fail("cannot sync", error);
  }
  // No retry on EINTR: Linux releases the descriptor even then.
  if (::close(fd) != 0) return fail("cannot close", errno);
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

Status ReadFile(const std::string& path, std::string* content) {
  if (content == nullptr) {
    return Status::InvalidArgument("ReadFile: content is null");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(ErrnoMessage("cannot open", path, errno));
  struct stat st;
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
