// The stock `omnimapper` program and plugin modules: what it lists and
// describes, a user's module on the command line and in a config, and the
// dynamic loader's own record (LD_DEBUG=files) that a pose-graph command
// loads none of PCL, OpenCV, Open3D or VTK while a module type does.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <sstream>

#include "cli_test_util.h"

namespace omnimapper {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::runOmnimapper;
using testing::slurp;

class PluginModulesCli : public testing::ScratchDirTest {
 protected:
  // The shared objects the dynamic loader opened during `omnimapper args...`.
  std::string loadedLibraries(const std::vector<std::string>& args) {
    const auto log = dir_ / "ld.log";
    EXPECT_EQ(setenv("LD_DEBUG", "files", 1), 0);
    const int rc = runOmnimapper(args, log);
    unsetenv("LD_DEBUG");
    EXPECT_EQ(rc, 0) << slurp(log);
    std::string opened;
    std::istringstream lines(slurp(log));
    for (std::string line; std::getline(lines, line);) {
      if (line.find("generating link map") != std::string::npos) {
        opened += line + "\n";
      }
    }
    return opened;
  }
};

TEST_F(PluginModulesCli, OptimizeLoadsNoHeavyLibrary) {
  const auto graph = dir_ / "square.g2o";
  std::ofstream(graph) << "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 1 1 0\n"
                          "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 100\n"
                          "EDGE_SE2 1 2 0 1 0 100 0 0 100 0 100\n"
                          "EDGE_SE2 2 0 -1 -1 0 100 0 0 100 0 100\n";
  const std::string opened =
      loadedLibraries({"optimize", graph.string(), "-o", (dir_ / "out.g2o").string()});
  EXPECT_THAT(opened, HasSubstr("libomnimapper_cli.so"));  // the loader's record is there
  EXPECT_THAT(opened, HasSubstr("libcholmod"));            // Ceres (static) needs it
  for (const char* heavy : {"libpcl_", "libopencv_", "libOpen3D", "libvtk", "libomnimapper_module_",
                            "libomnimapper_cli_tools"}) {
    EXPECT_THAT(opened, Not(HasSubstr(heavy))) << heavy;
  }
}

TEST_F(PluginModulesCli, DescribingAModuleTypeLoadsThatModuleOnly) {
  const std::string opened = loadedLibraries({"plugins", "--describe", "tsdf_mesh"});
  EXPECT_THAT(opened, HasSubstr("libomnimapper_module_open3d.so"));
  EXPECT_THAT(opened, HasSubstr("libOpen3D"));
  EXPECT_THAT(opened, Not(HasSubstr("libomnimapper_module_pcl.so")));
  ASSERT_EQ(runOmnimapper({"plugins", "--describe", "tsdf_mesh"}, dir_ / "d.log"), 0);
  EXPECT_THAT(slurp(dir_ / "d.log"), HasSubstr("tsdf_mesh (output plugin)\n\n| parameter |"));
}

TEST_F(PluginModulesCli, AUsersModuleIsListedAndDescribed) {
  ASSERT_EQ(runOmnimapper({"plugins", "--module", TEST_GOOD_MODULE}, dir_ / "l.log"), 0)
      << slurp(dir_ / "l.log");
  EXPECT_THAT(slurp(dir_ / "l.log"), HasSubstr(" test_module_counter"));
  EXPECT_EQ(runOmnimapper({"plugins", "--module", TEST_WRONG_ABI_MODULE}, dir_ / "w.log"), 1);
  EXPECT_THAT(slurp(dir_ / "w.log"), HasSubstr("ABI mismatch"));
}

TEST_F(PluginModulesCli, ARunWithAMissingModuleNamesTheConfigLine) {
  const auto cfg = dir_ / "run.yaml";
  std::ofstream(cfg) << "dataset: {type: csv_log, path: data.csv}\n"
                        "plugin_modules:\n  - lib/libmissing.so\n";
  EXPECT_EQ(runOmnimapper({"run", cfg.string()}, dir_ / "r.log"), 1);
  EXPECT_THAT(slurp(dir_ / "r.log"),
              HasSubstr(cfg.string() + ":3: plugin_modules[0]: plugin module '" +
                        (dir_ / "lib/libmissing.so").string() + "': no such file"));
}

TEST_F(PluginModulesCli, ToolCommandsKeepTheirHelpAndErrors) {
  ASSERT_EQ(runOmnimapper({"simulate", "--help"}, dir_ / "h.log"), 0) << slurp(dir_ / "h.log");
  EXPECT_THAT(slurp(dir_ / "h.log"), HasSubstr("--world"));
  EXPECT_NE(runOmnimapper({"generate-graph", "-o", (dir_ / "g.g2o").string(), "--no-such-option"},
                          dir_ / "e.log"),
            0);
  EXPECT_THAT(slurp(dir_ / "e.log"), HasSubstr("--no-such-option"));
  ASSERT_EQ(runOmnimapper({"--help"}, dir_ / "top.log"), 0);
  EXPECT_THAT(slurp(dir_ / "top.log"), HasSubstr("Write synthetic sensor data"));
}

TEST_F(PluginModulesCli, AMissingManifestIsAClearError) {
  ASSERT_EQ(setenv("OMNIMAPPER_PLUGIN_DIR", dir_.c_str(), 1), 0);
  const int rc = runOmnimapper({"plugins"}, dir_ / "m.log");
  unsetenv("OMNIMAPPER_PLUGIN_DIR");
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(slurp(dir_ / "m.log"),
              HasSubstr("the stock plugin modules are missing: cannot read " +
                        (dir_ / "plugin_modules.manifest").string()));
}

}  // namespace
}  // namespace omnimapper
