// Unit tests of the incremental updates' own sparse Levenberg-Marquardt
// (src/backend/sparse_lm.h), through the public Backend API: a sliding update
// whose window covers the whole graph solves every variable with it, and must
// land on the optimum Ceres' batch solve finds from the same start -- plain,
// robust (Triggs' correction), without a prior (the gauge) and with a held
// variable. Plus the bookkeeping that replaced the whole-graph scans: a
// removed factor wakes exactly its variables, and the update after a settled
// batch activates only the window.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

#include "make_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "synthetic_graph.h"

namespace omnimapper::backend {
namespace {

using core::BackendMode;
using core::BackendOptions;
using core::X;
using testing::SyntheticGraph;
using testing::SyntheticOptions;
using testing::makeBackend;

BackendOptions tight(BackendMode mode) {
  BackendOptions o;
  o.mode = mode;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.max_iterations = 200;
  o.max_iterations_per_update = 200;
  o.window_size = 100000;  // the update's active set is the whole graph
  return o;
}

SyntheticOptions spiral(int dimension) {
  SyntheticOptions o;
  o.dimension = dimension;
  if (dimension == 2) {
    o.odometry_sigmas = Eigen::Vector3d(0.05, 0.03, 0.01);
    o.loop_sigmas = Eigen::Vector3d(0.08, 0.08, 0.015);
    o.seed = 2024;
  } else {
    o.poses_per_lap = 30;
    o.radius = 8.0;
    Eigen::VectorXd odo(6), loop(6);
    odo << 0.05, 0.05, 0.03, 0.005, 0.005, 0.008;
    loop << 0.08, 0.08, 0.08, 0.01, 0.01, 0.01;
    o.odometry_sigmas = odo;
    o.loop_sigmas = loop;
    o.seed = 77;
  }
  return o;
}

double maxDifference(const core::Backend& a, const core::Backend& b, std::size_t n) {
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    worst = std::max(worst, testing::tangentError(*a.estimate(X(k)), *b.estimate(X(k)))
                                .lpNorm<Eigen::Infinity>());
  }
  return worst;
}

// One sliding update over everything (sparse LM) against Ceres' batch solve,
// both from the odometry guess.
struct Pair {
  std::unique_ptr<core::Backend> sliding = makeBackend(tight(BackendMode::kSliding));
  std::unique_ptr<core::Backend> batch = makeBackend(tight(BackendMode::kBatch));
  core::UpdateStats update, reference;

  explicit Pair(const SyntheticGraph& g, const std::function<void(core::Backend&)>& prepare = {}) {
    for (auto* b : {sliding.get(), batch.get()}) {
      testing::loadGraph(*b, g, g.odometry_guess);
      if (prepare) prepare(*b);
    }
    update = sliding->update();
    reference = batch->optimizeBatch();
  }
};

class SparseLmAgainstCeres : public ::testing::TestWithParam<int> {};

TEST_P(SparseLmAgainstCeres, WholeGraphUpdateReachesTheBatchOptimum) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral(GetParam()));
  Pair p(g);
  ASSERT_TRUE(p.sliding && p.batch);
  EXPECT_FALSE(p.update.batch);
  EXPECT_EQ(p.update.active_variables, g.size());
  EXPECT_EQ(p.update.active_factors, g.factors().size());
  EXPECT_TRUE(p.update.converged) << p.update.message;
  EXPECT_GT(p.update.iterations, 1);  // from the odometry guess it takes several steps
  // Same cost definition: the initial costs agree exactly, the final ones at the optimum.
  EXPECT_NEAR(p.update.initial_cost, p.reference.initial_cost, 1e-9 * p.reference.initial_cost);
  EXPECT_NEAR(p.update.final_cost, p.reference.final_cost, 1e-8 * p.reference.final_cost);
  EXPECT_NEAR(p.sliding->chi2(), p.batch->chi2(), 1e-8 * p.batch->chi2());
  EXPECT_LT(maxDifference(*p.sliding, *p.batch, g.size()), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(TwoAndThreeD, SparseLmAgainstCeres, ::testing::Values(2, 3),
                         [](const auto& info) { return info.param == 2 ? "Pose2" : "Pose3"; });

TEST(SparseLm, RobustKernelsMatchCeresWithAnOutlier) {
  for (const char* text : {"huber:1.0", "cauchy:1.0"}) {
    SCOPED_TRACE(text);
    SyntheticOptions so = spiral(2);
    so.kernel = *core::RobustKernel::parse(text);
    SyntheticGraph g = testing::makeSpiralGraph(so);
    // A gross outlier loop (~150 sigma), so the kernels work in their robust range.
    const core::FactorPtr outlier = std::make_shared<core::BetweenPose2Factor>(
        X(20), X(140), testing::between(g.truth[20], g.truth[140]).pose2() * core::Pose2(10.0, -6.0, 1.0),
        testing::sigmasModel(so.loop_sigmas), so.kernel);
    Pair p(g, [&outlier](core::Backend& b) { ASSERT_TRUE(b.addFactor(outlier).ok()); });
    ASSERT_TRUE(p.sliding && p.batch);
    EXPECT_TRUE(p.update.converged) << p.update.message;
    EXPECT_NEAR(p.update.final_cost, p.reference.final_cost, 1e-8 * p.reference.final_cost);
    EXPECT_LT(maxDifference(*p.sliding, *p.batch, g.size()), 1e-6);
    // The kernel did its job: the outlier is still far from satisfied.
    EXPECT_GT(p.sliding->chi2(), 1000.0);
  }
}

TEST(SparseLm, WithoutAPriorTheOldestPoseHoldsTheGauge) {
  SyntheticOptions so = spiral(3);
  so.prior = false;
  const SyntheticGraph g = testing::makeSpiralGraph(so);
  Pair p(g);
  ASSERT_TRUE(p.sliding && p.batch);
  EXPECT_TRUE(p.update.converged) << p.update.message;
  EXPECT_EQ(testing::tangentError(*p.sliding->estimate(X(0)), g.odometry_guess[0]).norm(), 0.0);
  EXPECT_LT(maxDifference(*p.sliding, *p.batch, g.size()), 1e-6);
}

TEST(SparseLm, HeldVariablesStayAndTheRestMatchesCeres) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral(2));
  Pair p(g, [](core::Backend& b) {
    ASSERT_TRUE(b.setConstant(X(50), true).ok());
    ASSERT_TRUE(b.setConstant(X(51), true).ok());
  });
  ASSERT_TRUE(p.sliding && p.batch);
  EXPECT_TRUE(p.update.converged) << p.update.message;
  EXPECT_EQ(testing::tangentError(*p.sliding->estimate(X(50)), g.odometry_guess[50]).norm(), 0.0);
  EXPECT_EQ(testing::tangentError(*p.sliding->estimate(X(51)), g.odometry_guess[51]).norm(), 0.0);
  EXPECT_LT(maxDifference(*p.sliding, *p.batch, g.size()), 1e-6);
}

TEST(SlidingBookkeeping, ARemovedFactorWakesExactlyItsVariables) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral(2));
  BackendOptions o = tight(BackendMode::kSliding);
  o.window_size = 10;
  auto backend = makeBackend(o);
  ASSERT_TRUE(backend);
  const std::vector<core::FactorId> ids = testing::loadGraph(*backend, g, g.odometry_guess);
  backend->optimizeBatch();
  // Settled: nothing new, nothing woken, so only the window is active.
  EXPECT_EQ(backend->update().active_variables, 10u);
  // A loop closure between two poses outside the window (factors() order: prior first).
  std::size_t loop = 0;
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    if (g.edges[e].loop && g.edges[e].to < g.size() - 10) {
      loop = e;
      break;
    }
  }
  ASSERT_TRUE(g.edges[loop].loop);
  ASSERT_TRUE(backend->removeFactor(ids[1 + loop]));
  const core::UpdateStats woken = backend->update();
  EXPECT_EQ(woken.active_variables, 12u);
  EXPECT_FALSE(woken.batch);
}

// Absorb first: a long loop closure the window can take without strain costs
// a window solve; one the window cannot absorb activates every pose it spans.
TEST(SlidingLoops, AConsistentLoopIsAbsorbedAnInconsistentOneActivatesItsSpan) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral(2));
  BackendOptions o;
  o.mode = BackendMode::kSliding;
  o.window_size = 10;
  auto backend = makeBackend(o);
  ASSERT_TRUE(backend);
  testing::loadGraph(*backend, g, g.odometry_guess);
  backend->optimizeBatch();
  const std::size_t last = g.size() - 1;  // X(159); the window is X(150..159)
  const auto relative = [&](std::size_t from) {
    return testing::between(*backend->estimate(X(from)), *backend->estimate(X(last))).pose2();
  };
  const core::NoiseModel noise = testing::sigmasModel(Eigen::Vector3d(0.08, 0.08, 0.015));
  // Consistent with the optimum, but the window has drifted 0.5 m since
  // (chi2 ~ 40 at the current estimate): the window solve takes it back, so
  // no span is needed; the loop's other end is the only variable outside.
  const core::Pose2 consistent = relative(100);
  for (std::size_t k = last - 9; k <= last; ++k) {
    const core::Pose2 p = backend->estimate(X(k))->pose2();
    ASSERT_TRUE(backend->setEstimate(X(k), core::Variable::fromPose2(core::Pose2(p.x() + 0.5, p.y(), p.theta()))).ok());
  }
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(X(100), X(last), consistent, noise)).ok());
  const core::UpdateStats absorbed = backend->update();
  EXPECT_EQ(absorbed.active_variables, 11u);
  EXPECT_LT(testing::tangentError(*backend->estimate(X(last)), core::Variable::fromPose2(
                                      backend->estimate(X(100))->pose2() * consistent)).norm(), 0.05);
  // 2 m off (chi2 ~ 600): the loop X(60) .. X(159) is solved as a whole.
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(
                                     X(60), X(last), relative(60) * core::Pose2(2.0, 0.0, 0.0), noise))
                  .ok());
  const core::UpdateStats span = backend->update();
  EXPECT_GE(span.active_variables, last - 60 + 1);
  EXPECT_FALSE(span.batch);
}

}  // namespace
}  // namespace omnimapper::backend
