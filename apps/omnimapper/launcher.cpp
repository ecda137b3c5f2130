// omnimapper: the launcher. The commands (cli_main.cpp and the *_command.cpp
// files) live in the module libomnimapper_cli.so, which links Ceres,
// SuiteSparse, yaml-cpp and the rest of the core stack (30 shared
// libraries; PCL, OpenCV and Open3D are in further modules it loads on
// demand, CMakeLists.txt). `omnimapper --version` should pay none of that
// dynamic loading, so this program links only libc and libdl, answers
// `--version` itself, and loads the module for everything else, passing argv
// on unchanged (help texts keep the name the user typed).
//
// Where the module is: next to this program (the build tree), else at
// OMNIMAPPER_CLI_MODULE_RELATIVE from this program's folder (the install
// tree, e.g. ../lib/omnimapper). The environment variable
// OMNIMAPPER_CLI_MODULE overrides both.
#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#ifndef OMNIMAPPER_VERSION
#error "OMNIMAPPER_VERSION must be defined by the build"
#endif
#ifndef OMNIMAPPER_CLI_MODULE_RELATIVE
#error "OMNIMAPPER_CLI_MODULE_RELATIVE must be defined by the build"
#endif

namespace {

constexpr const char* kModuleName = "libomnimapper_cli.so";

// The folder of the running program, from /proc/self/exe (argv[0] may be a
// bare name found through PATH, or a symlink).
std::string programFolder() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  std::string path(buf);
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

bool exists(const std::string& path) { return access(path.c_str(), R_OK) == 0; }

std::string modulePath() {
  if (const char* env = std::getenv("OMNIMAPPER_CLI_MODULE"); env != nullptr && *env != '\0') {
    return env;
  }
  const std::string folder = programFolder();
  const std::string beside = folder + "/" + kModuleName;
  if (exists(beside)) return beside;
  return folder + "/" + OMNIMAPPER_CLI_MODULE_RELATIVE + "/" + kModuleName;
}

}  // namespace

int main(int argc, char** argv) {
  // CLI11 prints the same line for `--version` in the module; answering here
  // keeps the module (and its ~250 libraries) unloaded.
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("omnimapper %s\n", OMNIMAPPER_VERSION);
    return 0;
  }
  const std::string path = modulePath();
  void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (module == nullptr) {
    std::fprintf(stderr,
                 "omnimapper: error: cannot load the command module %s: %s\n"
                 "  (it is built and installed with the program; OMNIMAPPER_CLI_MODULE names "
                 "another copy)\n",
                 path.c_str(), dlerror());
    return 1;
  }
  using Entry = int (*)(int, char**);
  auto entry = reinterpret_cast<Entry>(dlsym(module, "omnimapper_cli_main"));
  if (entry == nullptr) {
    std::fprintf(stderr, "omnimapper: error: %s has no omnimapper_cli_main: %s\n", path.c_str(),
                 dlerror());
    return 1;
  }
  // The module stays loaded until exit: its static objects (loggers,
  // registries) are destroyed by the normal exit path.
  return entry(argc, argv);
}
