#include "omnimapper/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace omnimapper::io {

namespace {

std::string reason(int err) { return std::strerror(err); }

// A name no other writer uses at the same time: the process id separates
// processes, the counter separates threads and repeated calls in one process.
std::string temporaryName(const std::filesystem::path& path) {
  static std::atomic<unsigned long> counter{0};
  return path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
         std::to_string(counter.fetch_add(1));
}

}  // namespace

core::Status writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  // The temporary lives beside the target so that rename() stays inside one
  // file system and is atomic (POSIX rename replaces the target in one step).
  // No fsync: the goal is "never a truncated file after an interrupted run",
  // not durability across a power cut, and fsync on every export is slow.
  const std::string tmp = temporaryName(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    return core::Status::Error("cannot write '" + path.string() + "': cannot create temporary '" +
                               tmp + "': " + reason(err));
  }
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return core::Status::Error("cannot write '" + path.string() + "': " + reason(err));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  // close() can report a delayed write error (e.g. on network file systems).
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return core::Status::Error("cannot write '" + path.string() + "': " + reason(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return core::Status::Error("cannot write '" + path.string() + "': cannot rename '" + tmp +
                               "' over it: " + reason(err));
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::io
