// The `omnimapper` launcher (apps/omnimapper/launcher.cpp): `--version`
// without the command module gives the module's own line, every other
// command reaches the module, and a missing module is a clear error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include "cli_test_util.h"

namespace omnimapper {
namespace {

using ::testing::HasSubstr;
using testing::runOmnimapper;
using testing::slurp;

class Launcher : public testing::ScratchDirTest {};

TEST_F(Launcher, VersionIsTheModulesLineWithoutLoadingIt) {
  // The launcher's answer ...
  ASSERT_EQ(runOmnimapper({"--version"}, dir_ / "launcher.log"), 0);
  const std::string own = slurp(dir_ / "launcher.log");
  EXPECT_THAT(own, ::testing::MatchesRegex("omnimapper [0-9]+\\.[0-9]+\\.[0-9]+\n"));
  // ... equals CLI11's in the module (-v makes the launcher pass it on) ...
  ASSERT_EQ(runOmnimapper({"-v", "--version"}, dir_ / "module.log"), 0);
  EXPECT_EQ(slurp(dir_ / "module.log"), own);
  // ... and needs no module at all.
  ASSERT_EQ(setenv("OMNIMAPPER_CLI_MODULE", (dir_ / "missing.so").c_str(), 1), 0);
  EXPECT_EQ(runOmnimapper({"--version"}, dir_ / "alone.log"), 0);
  EXPECT_EQ(slurp(dir_ / "alone.log"), own);
  unsetenv("OMNIMAPPER_CLI_MODULE");
}

TEST_F(Launcher, MissingModuleIsAClearError) {
  const std::string missing = (dir_ / "missing.so").string();
  ASSERT_EQ(setenv("OMNIMAPPER_CLI_MODULE", missing.c_str(), 1), 0);
  EXPECT_EQ(runOmnimapper({"plugins"}, dir_ / "out.log"), 1);
  unsetenv("OMNIMAPPER_CLI_MODULE");
  const std::string log = slurp(dir_ / "out.log");
  EXPECT_THAT(log, HasSubstr("cannot load the command module " + missing));
  EXPECT_THAT(log, HasSubstr("OMNIMAPPER_CLI_MODULE"));
}

TEST_F(Launcher, CommandsReachTheModule) {
  ASSERT_EQ(runOmnimapper({"plugins"}, dir_ / "plugins.log"), 0);
  EXPECT_THAT(slurp(dir_ / "plugins.log"), HasSubstr("pose plugins:"));
  // Parse errors keep CLI11's exit codes and messages.
  EXPECT_NE(runOmnimapper({"no-such-command"}, dir_ / "bad.log"), 0);
  EXPECT_THAT(slurp(dir_ / "bad.log"), HasSubstr("A subcommand is required"));
}

}  // namespace
}  // namespace omnimapper
