// Helpers for tests that run the real omnimapper executable (its path comes
// from the build as OMNIMAPPER_EXE, never from the working directory).
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "text_file_util.h"

namespace omnimapper::testing {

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

/// How a run that runThenSignal() interrupted ended.
struct SignalledRun {
  int spawn_error = 0;     ///< posix_spawn's error number; 0: the program started
  bool signalled = false;  ///< the signal was delivered (kill() succeeded)
  bool exited = false;     ///< it ended within the stop timeout (else it was SIGKILLed)
  int status = 0;          ///< the waitpid() status when `exited`
  double stop_s = 0.0;     ///< seconds from the signal to the end (when `exited`)

  /// It started, got the signal and ended in time.
  bool stopped() const { return spawn_error == 0 && signalled && exited; }
  /// What went wrong when not stopped() ("" otherwise).
  std::string problem() const {
    if (spawn_error != 0) return "posix_spawn failed with error " + std::to_string(spawn_error);
    if (!signalled) return "the signal could not be sent";
    if (!exited) return "omnimapper did not stop within the stop timeout";
    return "";
  }
};

/// Starts `omnimapper run config` in the background with stdout and stderr into
/// `log`, waits for its first "progress:" line (the signal handler is installed and
/// the run loop turns; at most `start_timeout`), lets it play one more second, sends
/// `signal` and waits up to `stop_timeout` for it to end; SIGKILL after that.
inline SignalledRun runThenSignal(const std::filesystem::path& config,
                                  const std::filesystem::path& log, int signal,
                                  std::chrono::seconds start_timeout,
                                  std::chrono::seconds stop_timeout) {
  using Clock = std::chrono::steady_clock;
  SignalledRun r;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  const std::string exe = OMNIMAPPER_EXE, run = "run", cfg = config.string();
  char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>(run.c_str()),
                  const_cast<char*>(cfg.c_str()), nullptr};
  pid_t pid = 0;
  r.spawn_error = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (r.spawn_error != 0) return r;
  const auto started = Clock::now();
  while (slurp(log).find("progress:") == std::string::npos &&
         Clock::now() - started < start_timeout) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto t0 = Clock::now();
  r.signalled = ::kill(pid, signal) == 0;
  pid_t done = 0;
  while ((done = ::waitpid(pid, &r.status, WNOHANG)) == 0 && Clock::now() - t0 < stop_timeout) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.exited = done == pid;
  r.stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  return r;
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
