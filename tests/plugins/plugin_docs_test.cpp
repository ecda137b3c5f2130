// docs/plugins/<type>.md agrees with the code: for every registered type
// that has a parameter table (generated from its core::ParamSchema), the
// page holds that table verbatim -- the same rows, in the same order --
// so a parameter added, renamed or re-ranged in code fails here until the
// docs follow (`omnimapper plugins --describe TYPE` prints the table).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "text_file_util.h"

namespace omnimapper::plugins {
namespace {

using omnimapper::testing::slurp;

// The page of a type; graph_odometry and graph_edges are documented with
// their reader in g2o_graph.md.
std::filesystem::path pageOf(const std::string& type) {
  const std::filesystem::path docs = std::filesystem::path(OMNIMAPPER_SOURCE_DIR) / "docs" / "plugins";
  if (type == "graph_odometry" || type == "graph_edges") return docs / "g2o_graph.md";
  if (type == "lidar_odometry_between") return docs / "lidar_odometry.md";
  return docs / (type + ".md");
}

TEST(PluginDocsTest, EveryPageHoldsTheGeneratedParameterTable) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerBuiltinPlugins(registry).ok());
  int tables = 0;
  for (core::PluginKind kind : core::kPluginKinds) {
    for (const std::string& type : registry.types(kind)) {
      const core::ParamTable* table = registry.parameters(kind, type);
      if (table == nullptr) continue;
      ++tables;
      const std::filesystem::path page = pageOf(type);
      ASSERT_TRUE(std::filesystem::exists(page)) << page;
      const std::string text = slurp(page);
      EXPECT_NE(text.find(table->markdown()), std::string::npos)
          << page.string() << " lacks the parameter table of '" << type
          << "'; paste the output of `omnimapper plugins --describe " << type << "`:\n"
          << table->markdown();
    }
  }
  // Every built-in measurement, pose and output plugin declares a schema.
  EXPECT_EQ(tables, 18);
}

TEST(PluginDocsTest, PluginsHaveTablesAndReadersAreListedWithoutOne) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerBuiltinPlugins(registry).ok());
  for (core::PluginKind kind :
       {core::PluginKind::kMeasurement, core::PluginKind::kPose, core::PluginKind::kOutput}) {
    for (const std::string& type : registry.types(kind)) {
      EXPECT_NE(registry.parameters(kind, type), nullptr) << type;
    }
  }
  EXPECT_EQ(registry.parameters(core::PluginKind::kPose, "gps"), nullptr);  // wrong kind
  EXPECT_EQ(registry.parameters(core::PluginKind::kMeasurement, "no_such"), nullptr);
  ASSERT_NE(registry.parameters(core::PluginKind::kMeasurement, "scan_matcher_2d"), nullptr);
  EXPECT_EQ(registry.parameters(core::PluginKind::kMeasurement, "scan_matcher_2d")->rows.size(),
            53u);  // + max_grid_cells, max_odometry_step (issue 14), 9 loop_wide_* and
                   // loop_min_sigma_xy / loop_min_sigma_theta_deg (issue 13)
}

}  // namespace
}  // namespace omnimapper::plugins
