// Plugin modules (core/plugin/plugin_module.h, plugin_catalog.h) and the
// config's plugin_modules (runner/config_plugins.h), with real modules: the
// stock ones of the build and four test modules (tests/plugins/modules/).
#include "omnimapper/core/plugin/plugin_module.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>

#include "cli_test_util.h"
#include "omnimapper/core/plugin/plugin_catalog.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/runner/config_plugins.h"

namespace omnimapper {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class PluginModuleTest : public testing::ScratchDirTest {};

bool hasType(const core::PluginRegistry& r, core::PluginKind kind, const std::string& type) {
  const auto types = r.types(kind);
  return std::find(types.begin(), types.end(), type) != types.end();
}

TEST(PluginModuleAbiTest, HeaderVersionIsTheProjectVersion) {
  EXPECT_STREQ(OMNIMAPPER_RELEASE_VERSION, TEST_PROJECT_VERSION);
}

TEST(PluginModuleAbiTest, MismatchNamesBothBuilds) {
  const core::PluginModuleAbi host = core::thisBuildPluginAbi();
  EXPECT_EQ(core::pluginAbiMismatch(host, host), "");
  core::PluginModuleAbi other = host;
  other.omnimapper_version = "0.2.0";
  const std::string version = core::pluginAbiMismatch(other, host);
  EXPECT_THAT(version, HasSubstr("built for OmniMapper 0.2.0"));
  EXPECT_THAT(version, HasSubstr("this program is OmniMapper " OMNIMAPPER_RELEASE_VERSION));
  other = host;
  other.compiler = "Clang 99.0";
  EXPECT_THAT(core::pluginAbiMismatch(other, host), HasSubstr("Clang 99.0"));
  other = host;
  other.sizeof_registry += 8;
  EXPECT_THAT(core::pluginAbiMismatch(other, host),
              HasSubstr("sizeof(PluginRegistry) = " + std::to_string(host.sizeof_registry + 8)));
  other = host;
  other.struct_size += 4;  // a record of another layout: its strings are not read
  other.compiler = nullptr;
  EXPECT_THAT(core::pluginAbiMismatch(other, host), HasSubstr("ABI record of"));
}

TEST_F(PluginModuleTest, LoadsAModuleAndCreatesItsType) {
  core::PluginRegistry registry;
  auto loaded = core::loadPluginModule(TEST_GOOD_MODULE, registry);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ASSERT_EQ(loaded->types.size(), 1u);
  EXPECT_EQ(loaded->types[0].first, core::PluginKind::kMeasurement);
  EXPECT_EQ(loaded->types[0].second, "test_module_counter");
  core::ParameterMap params("plugins.c.params");
  auto plugin = registry.createMeasurementPlugin("test_module_counter", "c", params);
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  EXPECT_EQ((*plugin)->name(), "c");  // a virtual call into the module's code
  EXPECT_EQ((*plugin)->sensors(), std::vector<std::string>{"any"});
  // The module's factory checks keys with its own copy of core.
  params.set("bogus", 1.0);
  auto bad = registry.createMeasurementPlugin("test_module_counter", "c", params);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.error(), HasSubstr("bogus"));
}

TEST_F(PluginModuleTest, MissingFileIsAnError) {
  core::PluginRegistry registry;
  const fs::path missing = dir_ / "libnothing.so";
  auto loaded = core::loadPluginModule(missing, registry);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error(), "plugin module '" + missing.string() + "': no such file");
}

TEST_F(PluginModuleTest, NotASharedLibraryIsTheLoadersError) {
  const fs::path text = dir_ / "libtext.so";
  std::ofstream(text) << "not an ELF file\n";
  core::PluginRegistry registry;
  auto loaded = core::loadPluginModule(text, registry);
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.error(), HasSubstr("plugin module '" + text.string() + "': cannot load it: "));
}

TEST_F(PluginModuleTest, ALibraryWithoutEntryPointsIsNotAPluginModule) {
  core::PluginRegistry registry;
  auto loaded = core::loadPluginModule(TEST_NO_ENTRY_MODULE, registry);
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.error(), HasSubstr("not an OmniMapper plugin module (it has no "
                                        "omnimapper_plugin_abi entry point"));
  EXPECT_THAT(loaded.error(), HasSubstr(TEST_NO_ENTRY_MODULE));
}

TEST_F(PluginModuleTest, AnAbiMismatchSaysBothVersionsAndRegistersNothing) {
  core::PluginRegistry registry;
  auto loaded = core::loadPluginModule(TEST_WRONG_ABI_MODULE, registry);
  ASSERT_FALSE(loaded.ok());  // (its register function aborts: it did not run)
  const std::string abi = std::to_string(core::kPluginAbiVersion);
  const std::string next = std::to_string(core::kPluginAbiVersion + 1);
  EXPECT_THAT(loaded.error(), HasSubstr("ABI mismatch: it was built for plugin ABI " + next));
  EXPECT_THAT(
      loaded.error(),
      HasSubstr("this program is OmniMapper " OMNIMAPPER_RELEASE_VERSION " (plugin ABI " + abi));
  for (core::PluginKind kind : core::kPluginKinds) EXPECT_TRUE(registry.types(kind).empty());
}

TEST(PluginCatalogTest, TheManifestListsWhatEachStockModuleRegisters) {
  auto catalog = core::PluginCatalog::open(TEST_STOCK_MODULE_DIR);
  ASSERT_TRUE(catalog.ok()) << catalog.error();
  ASSERT_FALSE(catalog->entries().empty());
  std::set<fs::path> modules;
  for (const auto& e : catalog->entries()) modules.insert(e.module);
  EXPECT_EQ(modules.size(), 3u);  // pcl, opencv, open3d
  // The linked group plus every module is exactly registerBuiltinPlugins.
  core::PluginRegistry all, split;
  ASSERT_TRUE(plugins::registerBuiltinPlugins(all).ok());
  ASSERT_TRUE(plugins::registerLinkedPlugins(split).ok());
  for (const fs::path& m : modules) {
    core::PluginRegistry alone;
    auto loaded = core::loadPluginModule(m, alone);
    ASSERT_TRUE(loaded.ok()) << loaded.error();
    std::set<std::string> listed, registered;
    for (const auto& e : catalog->entries()) {
      if (e.module == m) listed.insert(std::string(core::pluginKindWord(e.kind)) + " " + e.type);
    }
    for (const auto& [kind, type] : loaded->types) {
      registered.insert(std::string(core::pluginKindWord(kind)) + " " + type);
    }
    EXPECT_EQ(listed, registered) << m;
    ASSERT_TRUE(core::loadPluginModule(m, split).ok());
  }
  for (core::PluginKind kind : core::kPluginKinds) {
    EXPECT_EQ(split.types(kind), all.types(kind)) << core::pluginKindName(kind);
  }
}

TEST(PluginCatalogTest, EnsureTypeLoadsOnlyTheModuleOfThatType) {
  auto catalog = core::PluginCatalog::open(TEST_STOCK_MODULE_DIR);
  ASSERT_TRUE(catalog.ok()) << catalog.error();
  core::PluginRegistry registry;
  ASSERT_TRUE(plugins::registerLinkedPlugins(registry).ok());
  EXPECT_FALSE(hasType(registry, core::PluginKind::kOutput, "tsdf_mesh"));
  ASSERT_TRUE(catalog->ensureType("tsdf_mesh", registry).ok());
  EXPECT_TRUE(hasType(registry, core::PluginKind::kOutput, "tsdf_mesh"));
  EXPECT_FALSE(hasType(registry, core::PluginKind::kDatasetReader, "pcd_sequence"));  // PCL's
  // Idempotent; linked and unknown types need no module.
  EXPECT_TRUE(catalog->ensureType("tsdf_mesh", registry).ok());
  EXPECT_TRUE(catalog->ensureType("gps", registry).ok());
  EXPECT_TRUE(catalog->ensureType("no_such_type", registry).ok());
}

TEST_F(PluginModuleTest, AManifestLineThatIsWrongNamesItself) {
  std::ofstream(dir_ / core::kPluginManifestName)
      << "# comment\noutput tsdf_mesh libx.so\nsensor gps liby.so\n";
  auto catalog = core::PluginCatalog::open(dir_);
  ASSERT_FALSE(catalog.ok());
  EXPECT_THAT(catalog.error(),
              HasSubstr(core::kPluginManifestName + std::string(":3: unknown kind 'sensor'")));
  auto missing = core::PluginCatalog::open(dir_ / "nowhere");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.error(), HasSubstr("the stock plugin modules are missing"));
}

TEST(PluginCatalogTest, AUserModuleMayNotReuseAStockType) {
  auto catalog = core::PluginCatalog::open(TEST_STOCK_MODULE_DIR);
  ASSERT_TRUE(catalog.ok()) << catalog.error();
  core::PluginRegistry registry;
  const core::Status s = catalog->loadUserModule(TEST_DUPLICATE_MODULE, registry);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("registers output plugin 'tsdf_mesh', a type of the stock "
                                     "module libomnimapper_module_open3d.so"));
}

TEST(PluginCatalogTest, AUserModuleMayNotReuseALinkedType) {
  // The good module's type registered twice: the registry's duplicate error.
  core::PluginCatalog catalog;
  core::PluginRegistry registry;
  ASSERT_TRUE(
      registry
          .registerMeasurementPlugin("test_module_counter",
                                     [](const std::string&, const core::ParameterMap&)
                                         -> core::Result<std::unique_ptr<core::MeasurementPlugin>> {
                                       return core::Status::Error("unused");
                                     })
          .ok());
  const core::Status s = catalog.loadUserModule(TEST_GOOD_MODULE, registry);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("'test_module_counter' is already registered"));
}

// The config side: `plugin_modules:` paths, resolved against the config's folder.
constexpr char kConfigHead[] = "dataset: {type: csv_log, path: data.csv}\n";

TEST_F(PluginModuleTest, ConfigPluginModulesAreResolvedAndWrittenBack) {
  auto config = io::parseConfig(
      std::string(kConfigHead) + "plugin_modules: [libmine.so, /abs/libtheirs.so]\n", "run.yaml",
      "/cfg");
  ASSERT_TRUE(config.ok()) << config.error();
  ASSERT_EQ(config->plugin_modules.size(), 2u);
  EXPECT_EQ(config->plugin_modules[0].path, fs::path("/cfg/libmine.so"));
  EXPECT_EQ(config->plugin_modules[0].line, 2);
  EXPECT_EQ(config->plugin_modules[1].path, fs::path("/abs/libtheirs.so"));
  auto again = io::parseConfig(io::formatConfig(*config), "again.yaml");
  ASSERT_TRUE(again.ok()) << again.error();
  ASSERT_EQ(again->plugin_modules.size(), 2u);
  EXPECT_EQ(again->plugin_modules[0].path, fs::path("/cfg/libmine.so"));
}

TEST_F(PluginModuleTest, ConfigPluginModulesMustBeAListOfPaths) {
  auto scalar =
      io::parseConfig(std::string(kConfigHead) + "plugin_modules: libmine.so\n", "run.yaml");
  ASSERT_FALSE(scalar.ok());
  EXPECT_THAT(scalar.error(), HasSubstr("run.yaml:2:17: plugin_modules: expected a list"));
  auto map =
      io::parseConfig(std::string(kConfigHead) + "plugin_modules:\n  - {path: x}\n", "run.yaml");
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.error(), HasSubstr("run.yaml:3:5: plugin_modules[0]: expected the path"));
}

TEST_F(PluginModuleTest, ConfigModuleErrorsNameTheFileLineAndKey) {
  auto catalog = core::PluginCatalog::open(TEST_STOCK_MODULE_DIR);
  ASSERT_TRUE(catalog.ok()) << catalog.error();
  const fs::path cfg = dir_ / "run.yaml";
  std::ofstream(cfg) << kConfigHead << "plugin_modules:\n  - " << TEST_GOOD_MODULE
                     << "\n  - libmissing.so\n";
  auto config = io::loadConfig(cfg);
  ASSERT_TRUE(config.ok()) << config.error();
  core::PluginRegistry registry;
  const core::Status s = runner::loadConfigPlugins(*config, registry, *catalog);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), cfg.string() + ":4: plugin_modules[1]: plugin module '" +
                             (dir_ / "libmissing.so").string() + "': no such file");
  EXPECT_TRUE(hasType(registry, core::PluginKind::kMeasurement, "test_module_counter"));

  std::ofstream(cfg) << kConfigHead << "plugin_modules: [" << TEST_WRONG_ABI_MODULE << "]\n";
  config = io::loadConfig(cfg);
  ASSERT_TRUE(config.ok()) << config.error();
  const core::Status abi = runner::loadConfigPlugins(*config, registry, *catalog);
  ASSERT_FALSE(abi.ok());
  EXPECT_THAT(abi.message(), HasSubstr(cfg.string() + ":2: plugin_modules[0]: plugin module"));
  EXPECT_THAT(abi.message(), HasSubstr("ABI mismatch"));
}

TEST_F(PluginModuleTest, AConfigNamingModuleTypesLoadsTheirModules) {
  auto catalog = core::PluginCatalog::open(TEST_STOCK_MODULE_DIR);
  ASSERT_TRUE(catalog.ok()) << catalog.error();
  auto config = io::parseConfig(
      "dataset: {type: tum_rgbd, path: /nowhere}\n"
      "plugins:\n  - {type: rgbd_odometry, sensors: [rgbd]}\n"
      "output:\n  plugins:\n    - {type: tsdf_mesh}\n",
      "rgbd.yaml");
  ASSERT_TRUE(config.ok()) << config.error();
  core::PluginRegistry registry;
  ASSERT_TRUE(plugins::registerLinkedPlugins(registry).ok());
  ASSERT_TRUE(runner::loadConfigPlugins(*config, registry, *catalog).ok());
  EXPECT_TRUE(hasType(registry, core::PluginKind::kDatasetReader, "tum_rgbd"));
  EXPECT_TRUE(hasType(registry, core::PluginKind::kMeasurement, "rgbd_odometry"));
  EXPECT_TRUE(hasType(registry, core::PluginKind::kOutput, "tsdf_mesh"));
  EXPECT_FALSE(hasType(registry, core::PluginKind::kDatasetReader, "pcd_sequence"));
  // A module type made from the host: its factory's range check (module code)
  // reports a bad value with the key.
  core::ParameterMap params("output.plugins.tsdf_mesh.params");
  params.set("output_dir", std::string("/tmp"));
  params.set("voxel", -1.0);
  auto made = registry.createOutputPlugin("tsdf_mesh", "tsdf_mesh", params);
  ASSERT_FALSE(made.ok());
  EXPECT_THAT(made.error(), HasSubstr("voxel"));
}

}  // namespace
}  // namespace omnimapper
