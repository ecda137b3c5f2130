#include "fuzz_folder.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <system_error>

namespace omnimapper::fuzz {

namespace fs = std::filesystem;

std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string sep = kPartSeparator;
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t at = text.find(sep, begin);
    if (at == std::string::npos) break;
    parts.push_back(text.substr(begin, at - begin));
    begin = at + sep.size();
  }
  parts.push_back(text.substr(begin));
  return parts;
}

namespace {

fs::path chooseBase() {
  std::error_code ec;
  if (const char* env = std::getenv("OMNIMAPPER_FUZZ_DIR"); env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  if (fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0) return "/dev/shm";
  return fs::temp_directory_path(ec);
}

void removeRoot() {
  std::error_code ec;
  fs::remove_all(ScratchFolder::root(), ec);
}

}  // namespace

const fs::path& ScratchFolder::root() {
  // Created once per process; the atexit hook removes it again (a crashing
  // run leaves it behind, which scripts/fuzz.sh cleans with its base folder).
  static const fs::path dir = [] {
    const fs::path d = chooseBase() / ("omnimapper_fuzz." + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(d, ec);
    fs::create_directories(d, ec);
    std::atexit(removeRoot);
    return d;
  }();
  return dir;
}

void ScratchFolder::reset() {
  std::error_code ec;
  for (fs::directory_iterator it(root(), ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

fs::path ScratchFolder::write(const std::string& relative, const std::string& bytes) {
  const fs::path path = root() / relative;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

fs::path writeParts(const std::uint8_t* data, std::size_t size,
                    const std::vector<std::string>& files) {
  ScratchFolder::reset();
  const std::vector<std::string> parts = splitParts(data, size);
  for (std::size_t i = 0; i < files.size() && i < parts.size(); ++i) {
    ScratchFolder::write(files[i], parts[i]);
  }
  return ScratchFolder::root();
}

}  // namespace omnimapper::fuzz
