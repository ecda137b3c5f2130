#include "omnimapper/io/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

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

core::Status writeFileAtomicStreamed(
    const std::filesystem::path& path,
    const std::function<void(const AtomicFileSink& sink)>& produce) {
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
  int write_error = 0;
  produce([&](std::string_view piece) {
    const char* data = piece.data();
    std::size_t left = piece.size();
    while (left > 0 && write_error == 0) {
      const ssize_t n = ::write(fd, data, left);
      if (n < 0) {
        if (errno != EINTR) write_error = errno;
        continue;
      }
      data += n;
      left -= static_cast<std::size_t>(n);
    }
  });
  if (write_error != 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return core::Status::Error("cannot write '" + path.string() + "': " + reason(write_error));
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

core::Status writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  return writeFileAtomicStreamed(path, [&](const AtomicFileSink& sink) { sink(content); });
}

namespace {

// "<name>.tmp.<pid>.<n>": the pid, when `file` is one of writeFileAtomic's temporaries.
std::optional<long> temporaryPid(const std::string& file) {
  const std::size_t tmp = file.rfind(".tmp.");
  if (tmp == std::string::npos || tmp == 0) return std::nullopt;
  const std::string rest = file.substr(tmp + 5);  // "<pid>.<n>"
  const std::size_t dot = rest.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == rest.size()) return std::nullopt;
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) return std::nullopt;
  return std::stol(rest.substr(0, dot));
}

bool processRuns(long pid) {
  // kill(pid, 0) delivers nothing; EPERM means it runs under another user.
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

}  // namespace

std::size_t removeStaleTemporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  std::size_t removed = 0;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::optional<long> pid = temporaryPid(name);
    if (!pid || *pid == static_cast<long>(::getpid()) || processRuns(*pid)) continue;
    std::error_code rm;
    if (it->is_regular_file(rm) && std::filesystem::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

namespace {

// Modification time of every regular file in `dir`, by name.
std::map<std::string, std::filesystem::file_time_type> fileTimes(const std::filesystem::path& dir) {
  std::map<std::string, std::filesystem::file_time_type> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e;
    if (!it->is_regular_file(e)) continue;
    const auto t = std::filesystem::last_write_time(it->path(), e);
    if (!e) out[it->path().filename().string()] = t;
  }
  return out;
}

}  // namespace

core::Result<RunStart> beginRun(const std::filesystem::path& dir) {
  const std::filesystem::path manifest = dir / kManifestName;
  RunStart start;
  std::ifstream in(manifest);
  if (!in) {
    start.existing = fileTimes(dir);
    return start;
  }
  std::size_t& removed = start.removed;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t tab = line.find('\t');
    const std::string name = tab == std::string::npos ? line : line.substr(tab + 1);
    // Only plain names inside the folder: a hand-edited manifest must not
    // reach outside it.
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      continue;
    }
    std::error_code ec;
    if (std::filesystem::remove(dir / name, ec)) ++removed;
  }
  in.close();
  std::error_code ec;
  std::filesystem::remove(manifest, ec);
  if (ec) {
    return core::Status::Error("cannot remove the previous run's manifest '" + manifest.string() +
                               "': " + ec.message());
  }
  start.existing = fileTimes(dir);
  return start;
}

core::Status finishRun(const std::filesystem::path& dir, const RunStart& start) {
  std::set<std::string> names;  // sorted, so the manifest is stable
  std::map<std::string, std::uintmax_t> sizes;
  std::error_code ec;
  for (const auto& [name, written] : fileTimes(dir)) {
    if (name == kManifestName || temporaryPid(name)) continue;
    const auto before = start.existing.find(name);
    if (before != start.existing.end() && before->second == written) continue;  // untouched
    std::error_code e;
    names.insert(name);
    sizes[name] = std::filesystem::file_size(dir / name, e);
  }
  if (ec) return core::Status::Error("cannot list '" + dir.string() + "': " + ec.message());
  std::ostringstream out;
  out << "# omnimapper run manifest: the files of the last complete run (bytes, name)\n";
  for (const std::string& name : names) out << sizes[name] << "\t" << name << "\n";
  return writeFileAtomic(dir / kManifestName, out.str());
}

}  // namespace omnimapper::io
