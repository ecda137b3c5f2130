// PluginRegistry (unknown names list the known ones, duplicates, factory
// errors) and ParameterMap (typed getters naming the key and line).
#include "omnimapper/core/plugin/plugin_registry.h"

#include <gtest/gtest.h>

namespace omnimapper::core {
namespace {

class NullMotion : public PosePlugin {
 public:
  NullMotion(std::string name, double sigma) : name_(std::move(name)), sigma_(sigma) {}
  std::string name() const override { return name_; }
  RelativeMotion relativePose(Timestamp, Timestamp) const override {
    return RelativeMotion::available(Pose3(), Matrix6d::Identity() * sigma_ * sigma_);
  }
  double sigma() const { return sigma_; }

 private:
  std::string name_;
  double sigma_;
};

class CountingOutput : public OutputPlugin {
 public:
  explicit CountingOutput(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  Status onFinish(const MapSnapshot&) override { return Status::Ok(); }

 private:
  std::string name_;
};

// What a plugin library exposes: one explicit registration function.
void registerTestPlugins(PluginRegistry& r) {
  ASSERT_TRUE(r.registerPosePlugin(
                   "null_motion",
                   [](const std::string& name,
                      const ParameterMap& p) -> Result<std::unique_ptr<PosePlugin>> {
                     if (Status s = p.checkKnownKeys({"sigma"}); !s) return s;
                     auto sigma = p.getDouble("sigma", 1.0);
                     if (!sigma) return sigma.status();
                     if (*sigma <= 0.0)
                       return Status::Error(p.describeKey("sigma") + " must be > 0");
                     return std::unique_ptr<PosePlugin>(std::make_unique<NullMotion>(name, *sigma));
                   })
                  .ok());
  ASSERT_TRUE(r.registerOutputPlugin("counter", [](const std::string& name, const ParameterMap&) {
                 return Result<std::unique_ptr<OutputPlugin>>(
                     std::make_unique<CountingOutput>(name));
               }).ok());
  ASSERT_TRUE(
      r.registerOutputPlugin("trajectory", [](const std::string& name, const ParameterMap&) {
         return Result<std::unique_ptr<OutputPlugin>>(std::make_unique<CountingOutput>(name));
       }).ok());
}

TEST(PluginRegistryTest, CreatesRegisteredTypesWithParameters) {
  PluginRegistry r;
  registerTestPlugins(r);
  ParameterMap p("plugins.nm");
  p.set("sigma", 0.25, 7);
  auto made = r.createPosePlugin("null_motion", "nm", p);
  ASSERT_TRUE(made.ok()) << made.error();
  EXPECT_EQ((*made)->name(), "nm");
  EXPECT_DOUBLE_EQ(dynamic_cast<NullMotion&>(**made).sigma(), 0.25);
  EXPECT_EQ(r.outputPluginTypes(), (std::vector<std::string>{"counter", "trajectory"}));
  EXPECT_EQ(r.posePluginTypes(), std::vector<std::string>{"null_motion"});
  EXPECT_TRUE(r.measurementPluginTypes().empty());
}

TEST(PluginRegistryTest, UnknownTypeListsKnownOnes) {
  PluginRegistry r;
  registerTestPlugins(r);
  auto made = r.createOutputPlugin("trajectry", "traj", ParameterMap());
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.error().find("unknown output plugin type 'trajectry'"), std::string::npos)
      << made.error();
  EXPECT_NE(made.error().find("counter trajectory"), std::string::npos) << made.error();
  auto none = r.createMeasurementPlugin("icp", "icp", ParameterMap());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("none registered"), std::string::npos);
  EXPECT_FALSE(r.createDatasetReader("tum", "d", ParameterMap()).ok());
}

TEST(PluginRegistryTest, DuplicateAndNullFactoriesAreRefused) {
  PluginRegistry r;
  registerTestPlugins(r);
  Status s = r.registerOutputPlugin("counter", [](const std::string& n, const ParameterMap&) {
    return Result<std::unique_ptr<OutputPlugin>>(std::make_unique<CountingOutput>(n));
  });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("already registered"), std::string::npos);
  EXPECT_FALSE(r.registerMeasurementPlugin("x", nullptr).ok());
  EXPECT_FALSE(r.registerMeasurementPlugin("", [](const std::string&, const ParameterMap&) {
                  return Result<std::unique_ptr<MeasurementPlugin>>(Status::Error("never"));
                }).ok());
  ASSERT_TRUE(r.registerOutputPlugin("broken", [](const std::string&, const ParameterMap&) {
                 return Result<std::unique_ptr<OutputPlugin>>(std::unique_ptr<OutputPlugin>());
               }).ok());
  auto made = r.createOutputPlugin("broken", "b", ParameterMap());
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.error().find("no object"), std::string::npos);
}

TEST(PluginRegistryTest, FactoryErrorsNameThePluginAndKey) {
  PluginRegistry r;
  registerTestPlugins(r);
  ParameterMap p("plugins.nm");
  p.set("sigma", "wide", 12);
  auto made = r.createPosePlugin("null_motion", "nm", p);
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.error().find("pose plugin 'nm' (type null_motion)"), std::string::npos)
      << made.error();
  EXPECT_NE(made.error().find("plugins.nm.sigma (line 12): expected a double, got string \"wide\""),
            std::string::npos)
      << made.error();
  ParameterMap q("plugins.nm");
  q.set("sigmma", 1.0, 3);
  made = r.createPosePlugin("null_motion", "nm", q);
  ASSERT_FALSE(made.ok());
  EXPECT_NE(
      made.error().find("plugins.nm.sigmma (line 3): unknown parameter; did you mean 'sigma'?"),
      std::string::npos)
      << made.error();
}

TEST(ParameterMapTest, TypedGettersAndDefaults) {
  ParameterMap p("x");
  p.set("flag", true);
  p.set("count", 3);
  p.set("big", std::int64_t{1} << 40);
  p.set("ratio", 0.5);
  p.set("name", "lidar");
  p.set("v", std::vector<double>{1, 2, 3});
  EXPECT_TRUE(*p.getBool("flag"));
  EXPECT_EQ(*p.getInt("count"), 3);
  EXPECT_EQ(*p.getInt("big"), std::int64_t{1} << 40);
  EXPECT_DOUBLE_EQ(*p.getDouble("ratio"), 0.5);
  EXPECT_DOUBLE_EQ(*p.getDouble("count"), 3.0);  // int accepted as double
  EXPECT_EQ(*p.getString("name"), "lidar");
  EXPECT_EQ(*p.getVector("v"), (std::vector<double>{1, 2, 3}));
  EXPECT_FALSE(p.getInt("ratio").ok());  // no double -> int
  EXPECT_FALSE(p.getBool("count").ok());
  EXPECT_FALSE(p.getString("count").ok());
  auto missing = p.getDouble("absent");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error(), "x.absent: missing required parameter");
  EXPECT_DOUBLE_EQ(*p.getDouble("absent", 2.0), 2.0);
  EXPECT_FALSE(p.getDouble("name", 2.0).ok());  // present with the wrong type: still an error
  EXPECT_EQ(p.keys(), (std::vector<std::string>{"big", "count", "flag", "name", "ratio", "v"}));
  EXPECT_TRUE(p.checkKnownKeys({"big", "count", "flag", "name", "ratio", "v"}).ok());
}

}  // namespace
}  // namespace omnimapper::core
