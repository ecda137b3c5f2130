// Unit tests of backend::createCeresBackend on synthetic graphs with known ground truth
// (synthetic_graph.h, fixed seeds): recovery to within the noise in batch mode (chi2 at its
// expectation, every pose within its own marginal covariance), sliding mode against batch,
// removeFactor, marginal covariances against their closed form, robust kernels, the gauge
// and held-constant variables, and options validation.
#include "omnimapper/backend/ceres_backend.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "make_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "synthetic_graph.h"

namespace omnimapper::backend {
namespace {

using core::BackendMode;
using core::BackendOptions;
using core::Variable;
using core::X;
using testing::SyntheticGraph;
using testing::SyntheticOptions;

using testing::makeBackend;

BackendOptions modeOptions(BackendMode mode) {
  BackendOptions o;
  o.mode = mode;
  return o;
}

// Tolerances tight enough that two solves from different starting points agree to ~1e-10:
// LM from a good start converges quadratically, so these cost a step or two more.
BackendOptions tightOptions(BackendMode mode) {
  BackendOptions o = modeOptions(mode);
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.max_iterations = 200;
  return o;
}

// The default spiral: 2D, 4 laps of 40 poses.
SyntheticOptions spiral2D() {
  SyntheticOptions o;
  o.odometry_sigmas = Eigen::Vector3d(0.05, 0.03, 0.01);
  o.loop_sigmas = Eigen::Vector3d(0.08, 0.08, 0.015);
  o.seed = 2024;
  return o;
}

SyntheticOptions spiral3D() {
  SyntheticOptions o;
  o.dimension = 3;
  o.poses_per_lap = 30;
  o.radius = 8.0;
  Eigen::VectorXd odo(6), loop(6);
  odo << 0.05, 0.05, 0.03, 0.005, 0.005, 0.008;  // quaternion vector part ~ half the angle
  loop << 0.08, 0.08, 0.08, 0.01, 0.01, 0.01;
  o.odometry_sigmas = odo;
  o.loop_sigmas = loop;
  o.seed = 77;
  return o;
}

// The largest Mahalanobis distance^2 of the estimate from the truth over all poses, each in
// the pose's own marginal covariance (tangent space at the estimate).
struct PoseErrors {
  double max_mahalanobis2 = 0.0;
  double max_translation = 0.0;
};

PoseErrors poseErrors(core::Backend& backend, const SyntheticGraph& g, bool with_covariance) {
  PoseErrors out;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const auto est = backend.estimate(X(k));
    EXPECT_TRUE(est.has_value());
    if (!est) continue;
    const Eigen::VectorXd d = testing::tangentError(*est, g.truth[k]);
    out.max_translation = std::max(out.max_translation, d.head(g.dimension).norm());
    if (!with_covariance) continue;
    auto cov = backend.marginalCovariance(X(k));
    EXPECT_TRUE(cov.ok()) << cov.error();
    if (!cov.ok()) continue;
    const double m2 = d.dot(cov->ldlt().solve(d));
    out.max_mahalanobis2 = std::max(out.max_mahalanobis2, m2);
  }
  return out;
}

double maxTranslationError(const std::vector<Variable>& values, const SyntheticGraph& g) {
  double worst = 0.0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    worst = std::max(worst, testing::tangentError(values[k], g.truth[k]).head(g.dimension).norm());
  }
  return worst;
}

// chi2 quantiles with a tail probability below 1e-6 (so a union bound over a few hundred
// poses still leaves the test far from flaky): P(chi2_3 > 30) = 1.4e-6, P(chi2_6 > 40) = 5.6e-7.
double mahalanobisBound(int dimension) { return dimension == 2 ? 30.0 : 40.0; }

// ---------------------------------------------------------------------------------------
// 1. Batch recovery within the noise.

class BatchRecovery : public ::testing::TestWithParam<int> {};

TEST_P(BatchRecovery, Chi2AtExpectationAndPosesWithinTheirCovariance) {
  const SyntheticGraph g = testing::makeSpiralGraph(GetParam() == 2 ? spiral2D() : spiral3D());
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  testing::loadGraph(*backend, g, g.odometry_guess);
  const double chi2_initial = backend->chi2();
  const core::UpdateStats stats = backend->optimizeBatch();
  const double chi2 = backend->chi2();
  const double dof = g.degreesOfFreedom();

  EXPECT_TRUE(stats.converged) << stats.message;
  EXPECT_TRUE(stats.batch);
  EXPECT_EQ(stats.active_variables, g.size());
  EXPECT_EQ(stats.active_factors, g.factors().size());
  EXPECT_LT(stats.final_cost, stats.initial_cost);
  // The final cost is half the chi2 (no robust kernel).
  EXPECT_NEAR(stats.final_cost, 0.5 * chi2, 1e-9 * chi2);
  // At the optimum chi2 ~ chi2_dof: mean dof, standard deviation sqrt(2 dof).
  EXPECT_NEAR(chi2, dof, 4.0 * std::sqrt(2.0 * dof)) << "dof " << dof;
  // The odometry guess was far off, so this was a real optimisation.
  EXPECT_GT(chi2_initial, 20.0 * dof);

  const PoseErrors err = poseErrors(*backend, g, true);
  const double initial_err = maxTranslationError(g.odometry_guess, g);
  EXPECT_LT(err.max_mahalanobis2, mahalanobisBound(g.dimension));
  EXPECT_LT(err.max_translation, initial_err / 3.0);
  RecordProperty("chi2", std::to_string(chi2));
  RecordProperty("dof", std::to_string(dof));
  RecordProperty("max_mahalanobis2", std::to_string(err.max_mahalanobis2));
  RecordProperty("max_translation_error_m", std::to_string(err.max_translation));
  RecordProperty("initial_max_translation_error_m", std::to_string(initial_err));
}

INSTANTIATE_TEST_SUITE_P(TwoAndThreeD, BatchRecovery, ::testing::Values(2, 3),
                         [](const auto& info) { return info.param == 2 ? "Pose2" : "Pose3"; });

TEST(BatchRecovery, UpdateInBatchModeSolvesEverything) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral2D());
  auto a = makeBackend(modeOptions(BackendMode::kBatch));
  auto b = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(a && b);
  testing::loadGraph(*a, g, g.odometry_guess);
  testing::loadGraph(*b, g, g.odometry_guess);
  const core::UpdateStats sa = a->update();
  b->optimizeBatch();
  EXPECT_TRUE(sa.batch);
  EXPECT_EQ(sa.active_variables, g.size());
  EXPECT_NEAR(a->chi2(), b->chi2(), 1e-9 * b->chi2());
}

// ---------------------------------------------------------------------------------------
// 2. Sliding mode fed vertex by vertex, then a final batch: the same optimum as batch mode.

class SlidingVersusBatch : public ::testing::TestWithParam<int> {};

TEST_P(SlidingVersusBatch, FinalBatchChi2EqualsBatchMode) {
  const SyntheticGraph g = testing::makeSpiralGraph(GetParam() == 2 ? spiral2D() : spiral3D());
  auto batch = makeBackend(modeOptions(BackendMode::kBatch));
  auto sliding = makeBackend(modeOptions(BackendMode::kSliding));
  ASSERT_TRUE(batch && sliding);
  testing::loadGraph(*batch, g, g.odometry_guess);
  batch->optimizeBatch();
  const double chi2_batch = batch->chi2();

  const double chi2_last_update = testing::feedIncrementally(*sliding, g);
  EXPECT_EQ(sliding->numVariables(), g.size());
  EXPECT_EQ(sliding->numFactors(), g.factors().size());
  const core::UpdateStats final_batch = sliding->optimizeBatch();
  EXPECT_TRUE(final_batch.batch);
  EXPECT_TRUE(final_batch.converged) << final_batch.message;
  const double chi2_sliding = sliding->chi2();

  EXPECT_NEAR(chi2_sliding, chi2_batch, 1e-6 * chi2_batch);
  // The incremental estimate was already good before the final batch (the loop spans
  // were solved), not merely repaired by it: within 1% of the optimum (issue 2's target).
  EXPECT_LT(chi2_last_update, 1.01 * chi2_batch);
  // Same optimum, not just the same cost.
  double worst = 0.0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    worst = std::max(worst, testing::tangentError(*sliding->estimate(X(k)), *batch->estimate(X(k)))
                                .lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-4);
  RecordProperty("chi2_batch", std::to_string(chi2_batch));
  RecordProperty("chi2_after_last_update", std::to_string(chi2_last_update));
  RecordProperty("chi2_after_final_batch", std::to_string(chi2_sliding));
}

INSTANTIATE_TEST_SUITE_P(TwoAndThreeD, SlidingVersusBatch, ::testing::Values(2, 3),
                         [](const auto& info) { return info.param == 2 ? "Pose2" : "Pose3"; });

TEST(Sliding, UpdateOptimisesOnlyTheActiveSet) {
  const SyntheticGraph g = testing::makeSpiralGraph(spiral2D());
  BackendOptions o = modeOptions(BackendMode::kSliding);
  o.window_size = 10;
  o.relinearize_threshold = 0.001;  // the wildfire radius this test was sized for
  auto backend = makeBackend(o);
  ASSERT_TRUE(backend);
  // Feed 100 poses (two laps and a half, with the loops of the second and third lap).
  std::size_t next_edge = 0;
  core::UpdateStats last;
  for (std::size_t k = 0; k < 100; ++k) {
    const Variable value = k == 0 ? g.truth[0]
                                  : testing::compose(*backend->estimate(X(k - 1)), g.edges[next_edge].measurement);
    ASSERT_TRUE(backend->addVariable(X(k), value).ok());
    if (k == 0) {
      ASSERT_TRUE(backend->addFactor(g.prior).ok());
    }
    for (; next_edge < g.edges.size() && g.edges[next_edge].to == k; ++next_edge) {
      ASSERT_TRUE(backend->addFactor(g.edges[next_edge].factor).ok());
    }
    last = backend->update();
    EXPECT_FALSE(last.batch);
  }
  // Far fewer than the 100 variables, at least the window.
  EXPECT_GE(last.active_variables, 10u);
  EXPECT_LT(last.active_variables, 60u);
  RecordProperty("active_variables_last_update", static_cast<int>(last.active_variables));
}

// ---------------------------------------------------------------------------------------
// 4. removeFactor and addFactor errors.

// The 2D spiral plus one wrong loop closure between X(10) and X(90).
struct WrongLoop {
  SyntheticGraph g = testing::makeSpiralGraph(spiral2D());
  core::FactorPtr wrong = std::make_shared<core::BetweenPose2Factor>(
      X(10), X(90), testing::between(g.truth[10], g.truth[90]).pose2() * core::Pose2(1.5, -1.0, 0.2),
      testing::sigmasModel(Eigen::Vector3d(0.08, 0.08, 0.015)));
};

double maxPoseDifference(const core::Backend& a, const core::Backend& b, std::size_t n) {
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::VectorXd d = testing::tangentError(*a.estimate(X(k)), *b.estimate(X(k)));
    worst = std::max(worst, d.lpNorm<Eigen::Infinity>());
  }
  return worst;
}

class RemoveFactor : public ::testing::TestWithParam<BackendMode> {};

TEST_P(RemoveFactor, RestoresTheSolutionWithoutIt) {
  const WrongLoop w;
  auto with = makeBackend(tightOptions(GetParam()));
  auto without = makeBackend(tightOptions(BackendMode::kBatch));
  ASSERT_TRUE(with && without);
  testing::loadGraph(*with, w.g, w.g.odometry_guess);
  auto wrong_id = with->addFactor(w.wrong);
  ASSERT_TRUE(wrong_id.ok()) << wrong_id.error();
  with->optimizeBatch();
  testing::loadGraph(*without, w.g, w.g.odometry_guess);
  without->optimizeBatch();
  const std::size_t n = w.g.size();
  // The wrong loop really moved the solution.
  const double moved = maxPoseDifference(*with, *without, n);
  EXPECT_GT(moved, 0.05);

  ASSERT_TRUE(with->removeFactor(*wrong_id));
  EXPECT_EQ(with->numFactors(), without->numFactors());
  EXPECT_FALSE(with->removeFactor(*wrong_id)) << "removed twice";
  if (GetParam() == BackendMode::kBatch) {
    with->update();
  } else {
    with->update();
    with->optimizeBatch();
  }
  EXPECT_LT(maxPoseDifference(*with, *without, n), 1e-8);
  EXPECT_NEAR(with->chi2(), without->chi2(), 1e-10 * without->chi2());
  RecordProperty("max_pose_shift_by_wrong_loop", std::to_string(moved));
}

INSTANTIATE_TEST_SUITE_P(Modes, RemoveFactor,
                         ::testing::Values(BackendMode::kBatch, BackendMode::kSliding),
                         [](const auto& info) { return core::toString(info.param); });

TEST(RemoveFactor, UnknownIdReturnsFalse) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  EXPECT_FALSE(backend->removeFactor(0));
  EXPECT_FALSE(backend->removeFactor(12345));
  ASSERT_TRUE(backend->addVariable(X(0), Variable::fromPose2(core::Pose2())).ok());
  auto id = backend->addFactor(std::make_shared<core::PriorFactor>(
      X(0), Variable::fromPose2(core::Pose2()), core::NoiseModel::unit(3)));
  ASSERT_TRUE(id.ok());
  EXPECT_FALSE(backend->removeFactor(*id + 1));
  EXPECT_EQ(backend->numFactors(), 1u);
  EXPECT_TRUE(backend->removeFactor(*id));
  EXPECT_EQ(backend->numFactors(), 0u);
}

TEST(AddFactor, UnknownKeyFailsNamingTheKey) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  ASSERT_TRUE(backend->addVariable(X(1), Variable::fromPose2(core::Pose2())).ok());
  auto id = backend->addFactor(std::make_shared<core::BetweenPose2Factor>(
      X(1), X(42), core::Pose2(1, 0, 0), core::NoiseModel::unit(3)));
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.error().find("x42"), std::string::npos) << id.error();
  EXPECT_EQ(backend->numFactors(), 0u);
}

TEST(AddFactor, TypeMismatchFailsNamingTheKeyAndTypes) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  ASSERT_TRUE(backend->addVariable(X(1), Variable::fromPose2(core::Pose2())).ok());
  ASSERT_TRUE(backend->addVariable(X(2), Variable::fromPose2(core::Pose2())).ok());
  auto id = backend->addFactor(std::make_shared<core::BetweenPose3Factor>(
      X(1), X(2), core::Pose3(), core::NoiseModel::unit(6)));
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.error().find("x1"), std::string::npos) << id.error();
  EXPECT_NE(id.error().find("Pose3"), std::string::npos) << id.error();
  EXPECT_NE(id.error().find("Pose2"), std::string::npos) << id.error();
  EXPECT_EQ(backend->numFactors(), 0u);
  // A failed addFactor left nothing behind: the graph still optimises.
  EXPECT_TRUE(backend->optimizeBatch().converged);
}

TEST(AddVariable, DuplicateAndInvalidAreRejected) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  ASSERT_TRUE(backend->addVariable(X(1), Variable::fromPose2(core::Pose2())).ok());
  const core::Status dup = backend->addVariable(X(1), Variable::fromPose2(core::Pose2()));
  EXPECT_FALSE(dup.ok());
  EXPECT_NE(dup.message().find("x1"), std::string::npos) << dup.message();
  const core::Status nan = backend->addVariable(
      X(2), Variable::fromPose2(core::Pose2(std::nan(""), 0.0, 0.0)));
  EXPECT_FALSE(nan.ok());
  EXPECT_FALSE(backend->hasVariable(X(2)));
  EXPECT_FALSE(backend->setEstimate(X(1), Variable::fromPose3(core::Pose3())).ok());
}

// ---------------------------------------------------------------------------------------
// 5. Marginal covariance against the closed form on a straight chain.

TEST(MarginalCovariance, StraightChainMatchesForwardPropagation) {
  // A noise-free straight line along x (theta = 0, step L). At theta = 0 the tangent
  // coordinates of every pose are the world's, and one odometry step maps the covariance by
  // F = d(pose_{k+1}) / d(pose_k) = [1 0 0; 0 1 L; 0 0 1] plus the step's own covariance Q.
  // On a chain (a tree) the marginal of pose n is exactly that forward propagation; its x
  // entry is sp_x^2 + n * so_x^2.
  const int n = 25;
  const double L = 1.0;
  const Eigen::Vector3d sp(0.1, 0.2, 0.05), so(0.3, 0.15, 0.02);
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  for (int k = 0; k <= n; ++k) {
    ASSERT_TRUE(backend->addVariable(X(k), Variable::fromPose2(core::Pose2(L * k, 0.0, 0.0))).ok());
  }
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(
                   X(0), Variable::fromPose2(core::Pose2()), testing::sigmasModel(sp)))
                  .ok());
  for (int k = 1; k <= n; ++k) {
    ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(
                     X(k - 1), X(k), core::Pose2(L, 0.0, 0.0), testing::sigmasModel(so)))
                    .ok());
  }
  backend->optimizeBatch();
  EXPECT_LT(backend->chi2(), 1e-20);

  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(1, 2) = L;
  const Eigen::Matrix3d Q = so.cwiseAbs2().asDiagonal();
  Eigen::Matrix3d P = sp.cwiseAbs2().asDiagonal();
  for (int k = 0; k <= n; ++k) {
    if (k > 0) P = F * P * F.transpose() + Q;
    if (k % 4 != 0 && k != n) continue;
    auto cov = backend->marginalCovariance(X(k));
    ASSERT_TRUE(cov.ok()) << cov.error();
    ASSERT_EQ(cov->rows(), 3);
    ASSERT_EQ(cov->cols(), 3);
    const double var_x = sp.x() * sp.x() + k * so.x() * so.x();
    EXPECT_NEAR((*cov)(0, 0), var_x, 1e-9 * var_x) << "pose " << k;
    EXPECT_LT((*cov - P).norm(), 1e-9 * P.norm()) << "pose " << k << "\n" << *cov << "\nexpected\n" << P;
  }
}

TEST(MarginalCovariance, Pose3PriorOnlyIsTheNoiseCovariance) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  const core::Pose3 p(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                      Eigen::Vector3d(1, -2, 3));
  Eigen::VectorXd sigmas(6);
  sigmas << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03;
  ASSERT_TRUE(backend->addVariable(X(0), Variable::fromPose3(p)).ok());
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(X(0), Variable::fromPose3(p),
                                                                     testing::sigmasModel(sigmas)))
                  .ok());
  auto cov = backend->marginalCovariance(X(0));
  ASSERT_TRUE(cov.ok()) << cov.error();
  const Eigen::MatrixXd expected = sigmas.cwiseAbs2().asDiagonal();
  EXPECT_LT((*cov - expected).norm(), 1e-12) << *cov;
}

// A prior on X(0) and the pair X(5) - X(6) joined only to each other: the pair's absolute
// position is free (the prior elsewhere means the backend fixes no gauge).
std::unique_ptr<core::Backend> graphWithAFreePair() {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  for (int k : {0, 1, 5, 6}) {
    EXPECT_TRUE(backend->addVariable(X(k), Variable::fromPose2(core::Pose2(k, 0.0, 0.0))).ok());
  }
  EXPECT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(
                  X(0), Variable::fromPose2(core::Pose2()), core::NoiseModel::unit(3)))
                  .ok());
  for (auto [i, j] : {std::pair<int, int>{0, 1}, {5, 6}}) {
    EXPECT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(
                    X(i), X(j), core::Pose2(1, 0, 0), core::NoiseModel::unit(3)))
                    .ok());
  }
  return backend;
}

TEST(MarginalCovariance, UnconstrainedVariableIsAnError) {
  auto backend = graphWithAFreePair();
  ASSERT_TRUE(backend);
  for (int k : {5, 6}) {
    auto cov = backend->marginalCovariance(X(k));
    EXPECT_FALSE(cov.ok()) << "x" << k << " got a covariance:\n" << (cov.ok() ? *cov : Eigen::MatrixXd());
    if (!cov.ok()) {
      EXPECT_NE(cov.error().find("x" + std::to_string(k)), std::string::npos) << cov.error();
    }
  }
  auto unknown = backend->marginalCovariance(X(77));
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("x77"), std::string::npos) << unknown.error();
}

TEST(MarginalCovariance, VariableWithoutFactorsIsAnError) {
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  ASSERT_TRUE(backend->addVariable(X(0), Variable::fromPose2(core::Pose2())).ok());
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(
                   X(0), Variable::fromPose2(core::Pose2()), core::NoiseModel::unit(3)))
                  .ok());
  ASSERT_TRUE(backend->addVariable(X(9), Variable::fromPose2(core::Pose2(9, 0, 0))).ok());
  auto cov = backend->marginalCovariance(X(9));
  EXPECT_FALSE(cov.ok()) << "got a covariance:\n" << (cov.ok() ? *cov : Eigen::MatrixXd());
}

// The covariance of a variable depends only on its own connected component: a free
// component elsewhere (say, a landmark seen once, or a second robot not yet linked) must
// not make every other covariance fail.
TEST(MarginalCovariance, ConstrainedVariableIsUnaffectedByAFreeComponentElsewhere) {
  auto backend = graphWithAFreePair();
  ASSERT_TRUE(backend);
  auto cov = backend->marginalCovariance(X(1));
  ASSERT_TRUE(cov.ok()) << cov.error();
  // Unit prior plus a unit odometry step: var_x = 1 + 1.
  EXPECT_NEAR((*cov)(0, 0), 2.0, 1e-9) << *cov;
}

// ---------------------------------------------------------------------------------------
// 6. A robust kernel keeps one gross outlier from wrecking the estimate.

TEST(RobustKernel, HuberRejectsAGrossOutlierLoop) {
  auto run = [](const std::string& kernel_text, double* chi2_out) {
    SyntheticOptions so = spiral2D();
    auto kernel = core::RobustKernel::parse(kernel_text);
    EXPECT_TRUE(kernel.ok()) << kernel.error();
    so.kernel = *kernel;
    const SyntheticGraph g = testing::makeSpiralGraph(so);
    // The outlier: X(20) -> X(140) measured 12 m and 1 rad away from the truth, with the
    // confidence of a normal loop closure (a whitened error of ~150 sigma).
    const auto outlier = std::make_shared<core::BetweenPose2Factor>(
        X(20), X(140), testing::between(g.truth[20], g.truth[140]).pose2() * core::Pose2(10.0, -6.0, 1.0),
        testing::sigmasModel(so.loop_sigmas), *kernel);
    auto backend = makeBackend(modeOptions(BackendMode::kBatch));
    testing::loadGraph(*backend, g, g.odometry_guess);
    EXPECT_TRUE(backend->addFactor(outlier).ok());
    backend->optimizeBatch();
    *chi2_out = backend->chi2();
    return poseErrors(*backend, g, false).max_translation;
  };
  double chi2_huber = 0.0, chi2_plain = 0.0;
  const double err_huber = run("huber:1.0", &chi2_huber);
  const double err_plain = run("none", &chi2_plain);
  // The inlier graph alone recovers the truth to ~0.2 m (BatchRecovery); the Huber estimate
  // must stay in that range while the plain least-squares one is pulled by metres.
  EXPECT_LT(err_huber, 0.4);
  EXPECT_GT(err_plain, 1.5);
  EXPECT_GT(err_plain, 5.0 * err_huber);
  RecordProperty("max_translation_error_huber_m", std::to_string(err_huber));
  RecordProperty("max_translation_error_plain_m", std::to_string(err_plain));
  RecordProperty("chi2_huber", std::to_string(chi2_huber));
  RecordProperty("chi2_plain", std::to_string(chi2_plain));
}

TEST(RobustKernel, CostIsRobustifiedButChi2IsNot) {
  // One Pose2 prior with a 10-sigma error under huber:1: cost 0.5 * (2 * 1 * 10 - 1) = 9.5,
  // chi2 stays 100 (g2o's definition, no kernel).
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  ASSERT_TRUE(backend->addVariable(X(0), Variable::fromPose2(core::Pose2(10.0, 0.0, 0.0))).ok());
  ASSERT_TRUE(backend->addVariable(X(1), Variable::fromPose2(core::Pose2(10.0, 0.0, 0.0))).ok());
  ASSERT_TRUE(backend->setConstant(X(0), true).ok());
  ASSERT_TRUE(backend->setConstant(X(1), true).ok());
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(
                   X(0), X(1), core::Pose2(-10.0, 0.0, 0.0), core::NoiseModel::unit(3),
                   *core::RobustKernel::parse("huber:1.0")))
                  .ok());
  ASSERT_TRUE(backend->addVariable(X(2), Variable::fromPose2(core::Pose2())).ok());
  ASSERT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(
                   X(2), Variable::fromPose2(core::Pose2()), core::NoiseModel::unit(3)))
                  .ok());
  const core::UpdateStats s = backend->optimizeBatch();
  EXPECT_NEAR(backend->chi2(), 100.0, 1e-9);
  EXPECT_NEAR(s.final_cost, 9.5, 1e-9);
}

// ---------------------------------------------------------------------------------------
// 7. Gauge freedom and held-constant variables.

TEST(Gauge, GraphWithoutPriorStillOptimises) {
  SyntheticOptions so = spiral2D();
  so.prior = false;
  const SyntheticGraph g = testing::makeSpiralGraph(so);
  // Start far from the truth in the gauge too: shift and rotate the whole guess.
  const Variable shift = Variable::fromPose2(core::Pose2(3.0, -2.0, 0.5));
  std::vector<Variable> initial;
  for (const auto& v : g.odometry_guess) initial.push_back(testing::compose(shift, v));
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  ASSERT_TRUE(backend);
  testing::loadGraph(*backend, g, initial);
  const core::UpdateStats s = backend->optimizeBatch();
  EXPECT_TRUE(s.converged) << s.message;
  const double dof = g.degreesOfFreedom();
  EXPECT_NEAR(backend->chi2(), dof, 4.0 * std::sqrt(2.0 * dof));
  // The backend held the first pose where it was: the solution is the truth seen from there.
  EXPECT_EQ(backend->estimate(X(0))->value(), initial[0].value());
  double worst = 0.0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const Variable rel_est = testing::between(*backend->estimate(X(0)), *backend->estimate(X(k)));
    const Variable rel_true = testing::between(g.truth[0], g.truth[k]);
    worst = std::max(worst, testing::tangentError(rel_est, rel_true).head<2>().norm());
  }
  EXPECT_LT(worst, 0.4);
  // Covariances are relative to the held pose, hence defined.
  auto cov = backend->marginalCovariance(X(100));
  EXPECT_TRUE(cov.ok()) << cov.error();
}

TEST(Gauge, FixedVertexDoesNotMoveAndAnchorsTheGauge) {
  SyntheticOptions so = spiral2D();
  so.prior = false;
  const SyntheticGraph g = testing::makeSpiralGraph(so);
  for (BackendMode mode : {BackendMode::kBatch, BackendMode::kSliding}) {
    SCOPED_TRACE(core::toString(mode));
    auto backend = makeBackend(modeOptions(mode));
    ASSERT_TRUE(backend);
    // X(60) held at a deliberately wrong value; nothing else is fixed.
    std::vector<Variable> initial = g.odometry_guess;
    const Variable held = testing::compose(g.truth[60], Variable::fromPose2(core::Pose2(0.3, 0.2, 0.05)));
    initial[60] = held;
    testing::loadGraph(*backend, g, initial);
    ASSERT_TRUE(backend->setConstant(X(60), true).ok());
    const Variable x0_before = *backend->estimate(X(0));
    backend->update();
    backend->optimizeBatch();
    EXPECT_EQ(backend->estimate(X(60))->value(), held.value()) << "a FIX'ed vertex moved";
    // X(60) is the only anchor, so the oldest pose is free and moves.
    EXPECT_GT(testing::tangentError(*backend->estimate(X(0)), x0_before).norm(), 0.05);
    // The rest of the graph settles around the held vertex (its neighbours follow it).
    const Variable rel = testing::between(*backend->estimate(X(60)), *backend->estimate(X(61)));
    EXPECT_LT(testing::tangentError(rel, testing::between(g.truth[60], g.truth[61])).head<2>().norm(), 0.3);
    // Released, it moves again: perturbed, it returns to the optimum (now anchored by X(0)).
    ASSERT_TRUE(backend->setConstant(X(60), false).ok());
    ASSERT_TRUE(backend->setConstant(X(0), true).ok());
    const Variable kicked = testing::compose(held, Variable::fromPose2(core::Pose2(0.5, -0.5, 0.1)));
    ASSERT_TRUE(backend->setEstimate(X(60), kicked).ok());
    backend->optimizeBatch();
    EXPECT_LT(testing::tangentError(*backend->estimate(X(60)), held).norm(), 1e-4);
  }
  auto backend = makeBackend(modeOptions(BackendMode::kBatch));
  EXPECT_FALSE(backend->setConstant(X(3), true).ok());
}

// ---------------------------------------------------------------------------------------
// 8. Options validation names the option.

bool namesWord(const std::string& text, const std::string& word) {
  auto isIdent = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t pos = text.find(word); pos != std::string::npos; pos = text.find(word, pos + 1)) {
    const bool left = pos == 0 || !isIdent(text[pos - 1]);
    const bool right = pos + word.size() == text.size() || !isIdent(text[pos + word.size()]);
    if (left && right) return true;
  }
  return false;
}

struct BadOption {
  const char* name;
  void (*apply)(BackendOptions&);
};

class OptionsValidation : public ::testing::TestWithParam<BadOption> {};

TEST_P(OptionsValidation, CreateFailsNamingTheOption) {
  BackendOptions o;
  GetParam().apply(o);
  auto backend = createCeresBackend(o);
  ASSERT_FALSE(backend.ok()) << GetParam().name << " was accepted";
  EXPECT_TRUE(namesWord(backend.error(), GetParam().name)) << backend.error();
}

const BadOption kBadOptions[] = {
    {"window_size", [](BackendOptions& o) { o.window_size = -5; }},
    {"window_size", [](BackendOptions& o) { o.window_size = 0; }},
    {"lag", [](BackendOptions& o) { o.lag = 1; }},
    {"lag", [](BackendOptions& o) { o.lag = -100; }},
    {"max_iterations", [](BackendOptions& o) { o.max_iterations = 0; }},
    {"max_iterations_per_update", [](BackendOptions& o) { o.max_iterations_per_update = -1; }},
    {"num_threads", [](BackendOptions& o) { o.num_threads = 0; }},
    {"initial_trust_region_radius", [](BackendOptions& o) { o.initial_trust_region_radius = -1.0; }},
    {"function_tolerance", [](BackendOptions& o) { o.function_tolerance = 0.0; }},
    {"parameter_tolerance", [](BackendOptions& o) { o.parameter_tolerance = 2.0; }},
    {"gradient_tolerance", [](BackendOptions& o) { o.gradient_tolerance = std::nan(""); }},
    {"relinearize_threshold", [](BackendOptions& o) { o.relinearize_threshold = -0.1; }},
    {"relinearize_threshold", [](BackendOptions& o) { o.relinearize_threshold = std::nan(""); }},
    {"batch_every", [](BackendOptions& o) { o.batch_every = -1; }},
    {"loop_span_chi2_per_dim", [](BackendOptions& o) { o.loop_span_chi2_per_dim = -1.0; }},
};

INSTANTIATE_TEST_SUITE_P(Bad, OptionsValidation, ::testing::ValuesIn(kBadOptions),
                         [](const auto& info) {
                           return std::string(info.param.name) + "_" + std::to_string(info.index);
                         });

TEST(OptionsValidation, DefaultsAndEdgesOfTheRangesAreAccepted) {
  BackendOptions o;
  EXPECT_TRUE(createCeresBackend(o).ok());
  o.window_size = 1;
  o.lag = 2;
  o.batch_every = 0;
  o.loop_span_chi2_per_dim = 0.0;
  o.max_iterations = 1;
  o.max_iterations_per_update = 1;
  auto b = createCeresBackend(o);
  ASSERT_TRUE(b.ok()) << b.error();
  EXPECT_EQ((*b)->options().lag, 2);
  EXPECT_EQ((*b)->options().window_size, 1);
}

}  // namespace
}  // namespace omnimapper::backend
