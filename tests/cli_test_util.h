// Helpers for tests that run the real omnimapper executable (its path comes
// from the build as OMNIMAPPER_EXE, never from the working directory).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace omnimapper::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh, empty folder <tmp>/omnimapper_<name>_<pid> (tests may run in
/// parallel processes); whatever was there is removed.
inline std::filesystem::path freshTempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("omnimapper_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A fixture with a fresh, empty folder `dir_` for each test, named after the
/// test suite and the process (tests may run in parallel), removed afterwards.
class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = freshTempDir(info->test_suite_name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

#ifdef OMNIMAPPER_EXE
/// Runs `omnimapper args...` with stdout and stderr into `log`; the exit code
/// (-1 when it did not exit normally).
inline int runOmnimapper(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::string cmd = std::string("'") + OMNIMAPPER_EXE + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

/// The APE translation RMSE in `omnimapper eval --json` output; -1 when absent.
inline double apeRmseOfEvalJson(const std::string& json) {
  const std::size_t ape = json.find("\"ape\"");
  const std::size_t rmse = json.find("\"rmse\":", ape);
  if (ape == std::string::npos || rmse == std::string::npos) return -1.0;
  return std::strtod(json.c_str() + rmse + 7, nullptr);
}

}  // namespace omnimapper::testing
