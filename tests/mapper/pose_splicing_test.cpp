// Pose splicing: a pose created late, inside an interval that is already in
// the backend, must give exactly the graph (and so the optimum) of inserting
// it in order. The odometry is exact, so the two factors of a split interval
// compose to the removed one; the absolute measurements are noisy, so the
// optimum is not trivially the ground truth. Run on the test's dense
// Gauss-Newton backend and on the Ceres backend, in 2D and 3D.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "fake_backend.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/core/graph/position_factor.h"
#include "test_sources.h"

namespace omnimapper::core {
namespace {

using testing::ExactOdometry;

enum class BackendKind { kFake, kCeres };

std::unique_ptr<Backend> makeBackend(BackendKind kind) {
  if (kind == BackendKind::kFake) return std::make_unique<testing::FakeBackend>();
  BackendOptions o;
  o.mode = BackendMode::kBatch;
  o.max_iterations = 200;
  // Tight tolerances: the comparison is at 1e-9, so both runs must converge
  // far below that.
  o.function_tolerance = 1e-30;
  o.parameter_tolerance = 1e-15;
  o.gradient_tolerance = 1e-15;
  auto b = backend::createCeresBackend(o);
  EXPECT_TRUE(b.ok()) << b.error();
  return b.ok() ? std::move(b).value() : nullptr;
}

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

// Precise sensors on purpose: the comparison is at 1e-9, and a solver that
// stops on the relative cost change resolves the estimate only to about
// sqrt(2 * eps * cost / curvature). Stiff factors (large curvature) push that
// floor to ~1e-10 for Ceres; with loose ones it sits at ~1e-8 whatever the
// tolerances.
constexpr double kGpsSigma = 0.01;
constexpr double kOdomSigma = 0.005;
constexpr double kOdomBSigma = 0.02;

// One absolute-position measurement per stamp, identical in both runs.
struct Measurement {
  Timestamp t;
  Eigen::Vector3d z;
};

std::vector<Measurement> makeMeasurements(const std::vector<double>& times, int dim) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, kGpsSigma);
  std::vector<Measurement> out;
  for (double s : times) {
    Eigen::Vector3d p = dim == 2 ? Eigen::Vector3d(testing::groundTruth2(sec(s)).x(),
                                                   testing::groundTruth2(sec(s)).y(), 0.0)
                                 : testing::groundTruth3(sec(s)).translation();
    p += Eigen::Vector3d(noise(rng), noise(rng), dim == 2 ? 0.0 : noise(rng));
    out.push_back({sec(s), p});
  }
  return out;
}

Status addMeasurement(Mapper& m, const Measurement& z, int dim) {
  const Key k = m.getSymbolAtTime(z.t);
  FactorMetadata meta;
  meta.plugin = "gps";
  meta.time = TimeRange::at(z.t);
  if (dim == 2) {
    return m.addFactor(std::make_shared<PositionFactor2>(k, z.z.head<2>(), Eigen::Vector2d::Zero(),
                                                         *NoiseModel::isotropic(2, kGpsSigma)),
                       meta);
  }
  return m.addFactor(std::make_shared<PositionFactor3>(k, z.z, Eigen::Vector3d(0.1, 0, 0.2),
                                                       *NoiseModel::isotropic(3, kGpsSigma)),
                     meta);
}

std::unique_ptr<Mapper> makeMapper(BackendKind kind, int dim) {
  MapperOptions o;
  o.dimension = dim;
  o.anchor = AnchorMode::kNone;  // the measurements fix the map
  o.initial_pose2 = testing::groundTruth2(sec(0));
  o.initial_pose3 = testing::groundTruth3(sec(0));
  auto m = Mapper::create(o, makeBackend(kind));
  EXPECT_TRUE(m.ok()) << m.error();
  auto mapper = std::move(m).value();
  // Exact odometry against noisy positions: the estimate is a genuine
  // compromise, not the ground truth.
  mapper->addPoseSource(std::make_shared<ExactOdometry>("odom", dim, kOdomSigma));
  mapper->addPoseSource(std::make_shared<ExactOdometry>("odom_b", dim, kOdomBSigma));
  return mapper;
}

struct RunResult {
  double chi2 = 0.0;
  std::map<Timestamp, Variable> poses;
  std::size_t odom_edges = 0;
  MapperStatistics stats;
};

RunResult collect(Mapper& m) {
  RunResult r;
  r.chi2 = m.backend().chi2();
  auto snap = m.latestSnapshot();
  for (const auto& [t, k] : snap->trajectory) r.poses.emplace(t, snap->estimates.at(k));
  r.odom_edges = m.graph().edgesOfPlugin("odom").size() + m.graph().edgesOfPlugin("odom_b").size();
  r.stats = m.statistics();
  return r;
}

class PoseSplicingTest : public ::testing::TestWithParam<std::tuple<BackendKind, int>> {};

TEST_P(PoseSplicingTest, SplicedEqualsInOrderInsertion) {
  const auto [kind, dim] = GetParam();
  const std::vector<double> base_times = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  const std::vector<double> late_times = {2.5, 4.25};  // inside committed intervals
  const auto base = makeMeasurements(base_times, dim);
  const auto late = makeMeasurements(late_times, dim);

  // In order: every measurement arrives at its time.
  auto in_order = makeMapper(kind, dim);
  {
    std::vector<Measurement> all = base;
    all.insert(all.end(), late.begin(), late.end());
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
    for (const auto& z : all) {
      ASSERT_TRUE(addMeasurement(*in_order, z, dim).ok());
      ASSERT_TRUE(in_order->commit().ok());
    }
    ASSERT_TRUE(in_order->finish().ok());
  }

  // Late: the base run is committed and optimised first; the late
  // measurements then create poses inside committed intervals.
  auto spliced = makeMapper(kind, dim);
  {
    for (const auto& z : base) {
      ASSERT_TRUE(addMeasurement(*spliced, z, dim).ok());
      ASSERT_TRUE(spliced->commit().ok());
    }
    for (const auto& z : late) {
      ASSERT_TRUE(addMeasurement(*spliced, z, dim).ok());
      auto r = spliced->commit();
      ASSERT_TRUE(r.ok()) << r.error();
      EXPECT_EQ(r->splices, 1u);
      EXPECT_EQ(r->links_removed, 2u);  // both sources' factors of the split interval
      EXPECT_EQ(r->links_added, 4u);
    }
    ASSERT_TRUE(spliced->finish().ok());
  }

  const RunResult a = collect(*in_order);
  const RunResult b = collect(*spliced);
  EXPECT_EQ(a.stats.splices, 0u);
  EXPECT_EQ(b.stats.splices, 2u);
  EXPECT_EQ(a.odom_edges, b.odom_edges);  // nothing counted twice
  EXPECT_EQ(b.odom_edges, 2 * (base_times.size() + late_times.size() - 1));
  EXPECT_EQ(in_order->backend().numFactors(), spliced->backend().numFactors());
  EXPECT_GT(a.chi2, 1e-3);  // a real compromise, not a trivial zero
  EXPECT_NEAR(a.chi2, b.chi2, 1e-9);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  double max_diff = 0.0;
  for (const auto& [t, va] : a.poses) {
    ASSERT_TRUE(b.poses.count(t)) << t.toString();
    // Tangent-space difference: immune to the q / -q ambiguity.
    const Variable& vb = b.poses.at(t);
    Eigen::VectorXd delta(va.type().tangentDim());
    localCoordinates(va.type(), va.data(), vb.data(), delta.data());
    const double diff = delta.cwiseAbs().maxCoeff();
    EXPECT_LT(diff, 1e-9) << "pose at " << t.toString();
    max_diff = std::max(max_diff, diff);
  }
  RecordProperty("max_pose_difference", std::to_string(max_diff));
}

// The factors of the split interval leave both the backend and the graph
// (keeping them would count the motion over the interval twice).
TEST(PoseSplicingGraphTest, SplicedIntervalFactorsAreRemoved) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    const BackendKind kind = BackendKind::kFake;  // its factor list is inspectable
    auto m = makeMapper(kind, dim);
    const auto base = makeMeasurements({0.0, 1.0, 2.0}, dim);
    for (const auto& z : base) ASSERT_TRUE(addMeasurement(*m, z, dim).ok());
    ASSERT_TRUE(m->commit().ok());
    ASSERT_TRUE(addMeasurement(*m, makeMeasurements({1.5}, dim)[0], dim).ok());
    ASSERT_TRUE(m->commit().ok());
    // The spliced interval's factors are gone from the backend...
    const Key k1 = *m->findSymbolAtTime(sec(1.0));
    const Key k2 = *m->findSymbolAtTime(sec(2.0));
    const auto* fake = dynamic_cast<const testing::FakeBackend*>(&m->backend());
    ASSERT_NE(fake, nullptr);
    for (const auto& [id, f] : fake->factors()) {
      const auto& keys = f->keys();
      EXPECT_FALSE(keys.size() == 2 && keys[0] == k1 && keys[1] == k2) << "stale link " << id;
    }
    EXPECT_EQ(fake->factorsRemoved(), 2u);
    // ...and from the high-level graph.
    for (const auto& [id, e] : m->graph().edges()) {
      EXPECT_FALSE(e.vertices.size() == 2 && e.vertices[0] == k1 && e.vertices[1] == k2);
    }
  }
}

std::string paramName(const ::testing::TestParamInfo<std::tuple<BackendKind, int>>& info) {
  return std::string(std::get<0>(info.param) == BackendKind::kFake ? "Fake" : "Ceres") +
         std::to_string(std::get<1>(info.param)) + "D";
}

INSTANTIATE_TEST_SUITE_P(Backends, PoseSplicingTest,
                         ::testing::Combine(::testing::Values(BackendKind::kFake,
                                                              BackendKind::kCeres),
                                            ::testing::Values(2, 3)),
                         paramName);

}  // namespace
}  // namespace omnimapper::core
