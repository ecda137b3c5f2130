// Unit tests of the fixed-lag mode of backend::createCeresBackend.
//
// Exactness: on a linear-Gaussian problem marginalisation (the Schur complement of the
// Gauss-Newton system, turned into a LinearizedFactor) loses nothing, so the fixed-lag
// estimate (and marginal covariance) of the variables still in the window must equal the
// full batch one. Two such problems: a chain of 2-vectors (BetweenVectorFactor, a
// PriorFactor on the first, extra "loop" factors within the lag), and a chain of Pose2 on
// the x axis whose y and theta measurements are exact, which makes it linear in x on the
// subspace y = theta = 0 that the solver never leaves (see pose2AxisChain).
//
// Boundedness: over 20,000 Pose2 poses with lag 50 the solver state (memoryBytes,
// numVariables, numFactors), the process RSS and the CPU time per update stay flat; a
// non-pose chain tied to the poses leaves with them.
#include <gtest/gtest.h>

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <random>
#include <vector>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "make_backend.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "process_usage.h"
#include "synthetic_graph.h"

namespace omnimapper::backend {
namespace {

using core::BackendMode;
using core::BackendOptions;
using core::Key;
using core::Variable;

using testing::makeBackend;

// Tolerances for agreement to 1e-8 (and not just in cost): near the optimum a relative
// cost change says nothing below ~1e-16, i.e. ~1e-8 in the estimate, so the solve must stop
// on the step size instead; the huge trust region makes every step a Gauss-Newton step.
BackendOptions tight(BackendMode mode) {
  BackendOptions o;
  o.mode = mode;
  o.initial_trust_region_radius = 1e16;
  o.function_tolerance = 1e-30;
  o.parameter_tolerance = 1e-15;
  o.gradient_tolerance = 1e-30;
  o.max_iterations = 100;
  o.max_iterations_per_update = 20;
  return o;
}

// One step of a linear chain problem: the new variable, its initial value relative to the
// previous one, and the factors that arrive with it (all to earlier variables).
struct ChainStep {
  Key key;
  Eigen::VectorXd increment;  ///< measured x_k - x_{k-1}, to initialise x_k
  std::vector<core::FactorPtr> factors;
};

struct LinearChain {
  core::VariableType type;
  std::vector<ChainStep> steps;  ///< steps[0] carries the prior
};

// A random walk of `n` variables: prior on the first, odometry k-1 -> k, and a "loop" factor
// k-5 -> k every 3rd variable (always within a lag of >= 6).
template <typename MakeVar, typename MakeBetween>
LinearChain makeLinearChain(core::VariableType type, int n, std::uint64_t seed, MakeVar make_var,
                            MakeBetween make_between) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> truth(static_cast<std::size_t>(n)), truth_y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    truth[k] = 0.7 * k + 0.3 * std::sin(0.2 * k);
    truth_y[k] = -0.4 * k + 0.5 * std::cos(0.3 * k);
  }
  LinearChain chain;
  chain.type = type;
  for (int k = 0; k < n; ++k) {
    ChainStep step;
    step.key = core::X(static_cast<std::uint64_t>(k));
    if (k == 0) {
      step.factors.push_back(make_var(truth[0] + 0.1 * unit(rng), truth_y[0] + 0.1 * unit(rng), 0.1));
    } else {
      const double dx = truth[k] - truth[k - 1] + 0.05 * unit(rng);
      const double dy = truth_y[k] - truth_y[k - 1] + 0.05 * unit(rng);
      auto odo = make_between(k - 1, k, dx, dy, 0.05);
      step.increment = Eigen::Vector2d(dx, dy);
      step.factors.push_back(odo);
      if (k >= 5 && k % 3 == 0) {
        step.factors.push_back(make_between(k - 5, k, truth[k] - truth[k - 5] + 0.1 * unit(rng),
                                             truth_y[k] - truth_y[k - 5] + 0.1 * unit(rng), 0.1));
      }
    }
    chain.steps.push_back(std::move(step));
  }
  return chain;
}

LinearChain vectorChain(int n) {
  const auto type = core::VariableType::vector(2);
  return makeLinearChain(
      type, n, 11,
      [type](double x, double y, double sigma) -> core::FactorPtr {
        return std::make_shared<core::PriorFactor>(core::X(0), Variable(type, Eigen::Vector2d(x, y)),
                                                   testing::sigmasModel(Eigen::Vector2d::Constant(sigma)));
      },
      [type](int i, int j, double dx, double dy, double sigma) -> core::FactorPtr {
        return std::make_shared<core::BetweenVectorFactor>(
            core::X(static_cast<std::uint64_t>(i)), core::X(static_cast<std::uint64_t>(j)), type,
            Eigen::Vector2d(dx, dy), testing::sigmasModel(Eigen::Vector2d::Constant(sigma)));
      });
}

// Pose2 on the x axis: every measurement has y = theta = 0 exactly (only x is noisy). On
// the subspace y = theta = 0 the translation error of a between factor is x_j - x_i - z_x
// and every derivative coupling x to (y, theta) vanishes (d e_x / d theta_i is
// proportional to y_j - y_i = 0, and the (y, theta) gradient is proportional to the y and
// theta residuals, which are 0). The odometry guess starts on that subspace, each
// Gauss-Newton step keeps it there, and the problem in x is linear-Gaussian.
LinearChain pose2AxisChain(int n, Eigen::Vector3d sig_scale = Eigen::Vector3d(1.0, 0.5, 0.02)) {
  const auto type = core::VariableType::pose2();
  return makeLinearChain(
      type, n, 12,
      [sig_scale](double x, double /*y*/, double sigma) -> core::FactorPtr {
        return std::make_shared<core::PriorFactor>(core::X(0), Variable::fromPose2(core::Pose2(x, 0.0, 0.0)),
                                                   testing::sigmasModel(sigma * sig_scale));
      },
      [sig_scale](int i, int j, double dx, double /*dy*/, double sigma) -> core::FactorPtr {
        return std::make_shared<core::BetweenPose2Factor>(
            core::X(static_cast<std::uint64_t>(i)), core::X(static_cast<std::uint64_t>(j)),
            core::Pose2(dx, 0.0, 0.0), testing::sigmasModel(sigma * sig_scale));
      });
}

Variable initialValue(const LinearChain& chain, std::size_t k, const core::Backend& backend) {
  if (chain.type == core::VariableType::pose2()) {
    if (k == 0) return Variable::fromPose2(core::Pose2());
    const core::Pose2 prev = backend.estimate(chain.steps[k - 1].key)->pose2();
    return Variable::fromPose2(prev * core::Pose2(chain.steps[k].increment.x(), 0.0, 0.0));
  }
  if (k == 0) return Variable(chain.type, Eigen::Vector2d::Zero());
  return Variable(chain.type, backend.estimate(chain.steps[k - 1].key)->value() + chain.steps[k].increment);
}

void feed(core::Backend& backend, const LinearChain& chain, bool update_each) {
  for (std::size_t k = 0; k < chain.steps.size(); ++k) {
    ASSERT_TRUE(backend.addVariable(chain.steps[k].key, initialValue(chain, k, backend)).ok());
    for (const auto& f : chain.steps[k].factors) {
      auto id = backend.addFactor(f);
      ASSERT_TRUE(id.ok()) << id.error();
    }
    if (update_each) backend.update();
  }
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

// The fixed-lag run against a batch solve of the whole chain.
void expectFixedLagEqualsBatch(const LinearChain& chain, int lag) {
  const int n = static_cast<int>(chain.steps.size());
  auto batch = makeBackend(tight(BackendMode::kBatch));
  ASSERT_TRUE(batch);
  feed(*batch, chain, false);
  const core::UpdateStats bs = batch->optimizeBatch();
  ASSERT_TRUE(bs.converged) << bs.message;

  BackendOptions o = tight(BackendMode::kFixedLag);
  o.lag = lag;
  o.window_size = lag;  // every variable of the window is re-solved at each update
  auto fixed_lag = makeBackend(o);
  ASSERT_TRUE(fixed_lag);
  feed(*fixed_lag, chain, true);

  // Marginalisation happened: only the window is left (the variables a linear chain has
  // are all "poses" of the lag in the sense of the option's contract).
  EXPECT_LE(fixed_lag->numVariables(), static_cast<std::size_t>(lag))
      << "fixed-lag mode kept " << fixed_lag->numVariables() << " of " << n << " variables";

  auto maxDifference = [&](const char* when) {
    double worst = 0.0;
    int compared = 0;
    for (int k = n - lag; k < n; ++k) {
      const Key key = chain.steps[static_cast<std::size_t>(k)].key;
      const auto fl = fixed_lag->estimate(key);
      EXPECT_TRUE(fl.has_value()) << when << ": " << key.toString();
      if (!fl) continue;
      const Eigen::VectorXd d = testing::tangentError(*fl, *batch->estimate(key));
      worst = std::max(worst, d.lpNorm<Eigen::Infinity>());
      ++compared;
    }
    EXPECT_EQ(compared, lag);
    return worst;
  };
  const double after_updates = maxDifference("after the last update");
  EXPECT_LT(after_updates, 1e-8);
  // A batch solve of what is left (window + marginal prior) is the same optimum.
  fixed_lag->optimizeBatch();
  const double after_batch = maxDifference("after optimizeBatch");
  EXPECT_LT(after_batch, 1e-8);
  ::testing::Test::RecordProperty("max_difference_after_updates", sci(after_updates));
  ::testing::Test::RecordProperty("max_difference_after_batch", sci(after_batch));
  ::testing::Test::RecordProperty("variables_left", static_cast<int>(fixed_lag->numVariables()));
}

TEST(FixedLag, LinearVectorChainMatchesBatch) { expectFixedLagEqualsBatch(vectorChain(300), 30); }

TEST(FixedLag, LinearPose2AxisChainMatchesBatch) { expectFixedLagEqualsBatch(pose2AxisChain(300), 30); }

// The x coordinates of the exact optimum of pose2AxisChain, from its dense normal equations
// (the chain is linear in x): a certificate that the batch backend reference is right.
Eigen::VectorXd denseAxisSolution(const LinearChain& chain) {
  const int n = static_cast<int>(chain.steps.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const auto& step : chain.steps) {
    for (const auto& f : step.factors) {
      const double w = f->noiseModel().information()(0, 0);
      if (const auto* prior = dynamic_cast<const core::PriorFactor*>(f.get())) {
        H(0, 0) += w;
        g(0) += w * prior->measurement().value()[0];
        continue;
      }
      const auto* between = dynamic_cast<const core::BetweenPose2Factor*>(f.get());
      const auto i = static_cast<Eigen::Index>(between->keys()[0].index());
      const auto j = static_cast<Eigen::Index>(between->keys()[1].index());
      const double z = between->measurement().x();
      H(i, i) += w;
      H(j, j) += w;
      H(i, j) -= w;
      H(j, i) -= w;
      g(j) += w * z;
      g(i) -= w * z;
    }
  }
  return H.ldlt().solve(g);
}

TEST(FixedLag, BatchReferenceOfThePose2AxisChainIsExact) {
  const LinearChain chain = pose2AxisChain(300);
  const Eigen::VectorXd x = denseAxisSolution(chain);
  auto batch = makeBackend(tight(BackendMode::kBatch));
  ASSERT_TRUE(batch);
  feed(*batch, chain, false);
  batch->optimizeBatch();
  double worst = 0.0;
  for (std::size_t k = 0; k < chain.steps.size(); ++k) {
    const Eigen::VectorXd v = batch->estimate(chain.steps[k].key)->value();
    worst = std::max({worst, std::abs(v[0] - x[static_cast<Eigen::Index>(k)]), std::abs(v[1]), std::abs(v[2])});
  }
  EXPECT_LT(worst, 1e-9);
}

// Marginalisation is exact on a linear problem, so the window's marginal covariances are
// the batch ones too.
TEST(FixedLag, WindowCovarianceMatchesBatch) {
  const LinearChain chain = pose2AxisChain(120);
  const int n = 120, lag = 30;
  auto batch = makeBackend(tight(BackendMode::kBatch));
  ASSERT_TRUE(batch);
  feed(*batch, chain, false);
  batch->optimizeBatch();
  BackendOptions o = tight(BackendMode::kFixedLag);
  o.lag = lag;
  o.window_size = lag;
  auto fixed_lag = makeBackend(o);
  ASSERT_TRUE(fixed_lag);
  feed(*fixed_lag, chain, true);
  for (int k : {n - lag, n - lag / 2, n - 1}) {
    const Key key = core::X(static_cast<std::uint64_t>(k));
    auto expected = batch->marginalCovariance(key);
    ASSERT_TRUE(expected.ok()) << expected.error();
    auto cov = fixed_lag->marginalCovariance(key);
    EXPECT_TRUE(cov.ok()) << key.toString() << ": " << cov.error();
    if (!cov.ok()) continue;
    EXPECT_LT((*cov - *expected).norm(), 1e-8 * expected->norm())
        << key.toString() << "\n" << *cov << "\nbatch\n" << *expected;
  }
}

// A factor defined in the test (adding a factor type needs no backend change): the position
// of a Pose2 equals a 2-vector, e = t - v (e.g. a GPS-like offset state). It ties a non-pose
// chain to the poses, as velocities and IMU biases are tied in visual-inertial odometry.
class PositionEqualsVectorFactor : public core::Factor {
 public:
  PositionEqualsVectorFactor(Key pose, Key vec, core::NoiseModel noise)
      : Factor({pose, vec}, {core::VariableType::pose2(), core::VariableType::vector(2)}, std::move(noise)) {}
  std::string typeName() const override { return "PositionEqualsVector"; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override {
    const core::Pose2 p = core::Pose2::fromArray(x[0]);
    error[0] = p.x() - x[1][0];
    error[1] = p.y() - x[1][1];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      // d t / d delta = [R 0] for the retraction t + R delta_t (variable.h).
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.leftCols<2>() = p.rotationMatrix();
    }
    if (jacobians != nullptr && jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> J(jacobians[1]);
      J = -Eigen::Matrix2d::Identity();
    }
    return true;
  }
};

// Poses x_k with a chain of 2-vectors v_k (random walk v_{k-1} -> v_k) tied to them. The
// lag counts poses, and "the non-pose variables only they constrain" go with them
// (BackendOptions::lag): v_k is constrained by x_k, v_{k-1} and v_{k+1}, so once x_k and its
// neighbours are gone it must go too, or the state grows without bound and the marginal
// prior, whose blanket then holds every old v, grows quadratically.
TEST(FixedLag, NonPoseChainTiedToThePosesIsMarginalisedWithThem) {
  constexpr int kSteps = 150, kLag = 20;
  BackendOptions o;
  o.mode = BackendMode::kFixedLag;
  o.lag = kLag;
  o.window_size = 5;
  o.retain_marginalized_estimates = false;
  auto backend = makeBackend(o);
  ASSERT_TRUE(backend);
  const core::NoiseModel odo = testing::sigmasModel(Eigen::Vector3d(0.05, 0.05, 0.01));
  const core::NoiseModel walk = testing::sigmasModel(Eigen::Vector2d(0.1, 0.1));
  const core::NoiseModel tie = testing::sigmasModel(Eigen::Vector2d(0.2, 0.2));
  const auto vec2 = core::VariableType::vector(2);
  std::size_t bytes_half = 0, vars_half = 0;
  for (int k = 0; k < kSteps; ++k) {
    const auto uk = static_cast<std::uint64_t>(k);
    const core::Pose2 pose(1.0 * k, 0.0, 0.0);
    ASSERT_TRUE(backend->addVariable(core::X(uk), Variable::fromPose2(pose)).ok());
    ASSERT_TRUE(backend->addVariable(core::V(uk), Variable(vec2, pose.translation())).ok());
    if (k == 0) {
      ASSERT_TRUE(backend->addFactor(std::make_shared<core::PriorFactor>(
                       core::X(0), Variable::fromPose2(pose), testing::sigmasModel(Eigen::Vector3d::Constant(0.01))))
                      .ok());
    } else {
      ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenPose2Factor>(core::X(uk - 1), core::X(uk),
                                                                                core::Pose2(1.0, 0.0, 0.0), odo))
                      .ok());
      ASSERT_TRUE(backend->addFactor(std::make_shared<core::BetweenVectorFactor>(
                       core::V(uk - 1), core::V(uk), vec2, Eigen::Vector2d(1.0, 0.0), walk))
                      .ok());
    }
    ASSERT_TRUE(backend->addFactor(std::make_shared<PositionEqualsVectorFactor>(core::X(uk), core::V(uk), tie)).ok());
    backend->update();
    if (k + 1 == kSteps / 2) {
      bytes_half = backend->memoryBytes();
      vars_half = backend->numVariables();
    }
  }
  // kLag poses, and about as many vectors (those tied to the window's poses).
  EXPECT_LE(backend->numVariables(), static_cast<std::size_t>(2 * kLag + 2));
  EXPECT_EQ(backend->numVariables(), vars_half) << "the state grows with the run";
  EXPECT_LT(backend->memoryBytes(), bytes_half * 3 / 2) << "memoryBytes " << bytes_half << " at " << kSteps / 2;
  RecordProperty("variables_half", static_cast<int>(vars_half));
  RecordProperty("variables_end", static_cast<int>(backend->numVariables()));
  RecordProperty("memory_bytes_half", static_cast<int>(bytes_half));
  RecordProperty("memory_bytes_end", static_cast<int>(backend->memoryBytes()));
}

TEST(FixedLag, MarginalizedEstimatesAreRetainedOnlyWhenAsked) {
  const LinearChain chain = pose2AxisChain(60);
  for (bool retain : {true, false}) {
    SCOPED_TRACE(retain ? "retain" : "drop");
    BackendOptions o = tight(BackendMode::kFixedLag);
    o.lag = 10;
    o.retain_marginalized_estimates = retain;
    auto backend = makeBackend(o);
    ASSERT_TRUE(backend);
    feed(*backend, chain, true);
    EXPECT_EQ(backend->numVariables(), 10u);
    EXPECT_FALSE(backend->hasVariable(core::X(0)));
    EXPECT_TRUE(backend->hasVariable(core::X(59)));
    EXPECT_EQ(backend->estimate(core::X(0)).has_value(), retain);
    EXPECT_EQ(backend->estimates().size(), retain ? 60u : 10u);
  }
}

// ---------------------------------------------------------------------------------------
// Flat memory over an unbounded run.

using omnimapper::testing::residentBytes;

double threadCpuSeconds() { return omnimapper::testing::cpuSeconds(CLOCK_THREAD_CPUTIME_ID); }

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// True pose k of a robot driving laps of a circle of radius 30 m, 200 poses per lap.
core::Pose2 circlePose(std::size_t k) {
  const double a = 2.0 * M_PI * static_cast<double>(k) / 200.0;
  return core::Pose2(30.0 * std::cos(a), 30.0 * std::sin(a), a + M_PI / 2);
}

// The drive of MemoryStaysFlatOver20000Poses, generated on the fly so that the
// test itself holds nothing that grows: a prior on X(0), odometry k-1 -> k and,
// every 5 poses, a loop closure k-20 -> k; the last 40 factors are kept (bounded)
// for the final fit check.
class CircleDrive {
 public:
  static constexpr std::size_t kLoopSpan = 20;

  explicit CircleDrive(core::Backend& backend) : backend_(backend) {}

  // Adds X(k), initialised by composing the odometry onto the estimate of X(k-1), and its factors.
  ::testing::AssertionResult addPose(std::size_t k) {
    core::Pose2 guess = circlePose(0);
    core::Pose2 z_odo;
    if (k > 0) {
      z_odo = measure(k - 1, k, kOdoSigma);
      guess = backend_.estimate(core::X(k - 1))->pose2() * z_odo;
    }
    if (!backend_.addVariable(core::X(k), Variable::fromPose2(guess)).ok()) {
      return ::testing::AssertionFailure() << "variable " << k;
    }
    if (k == 0) {
      if (!backend_
               .addFactor(std::make_shared<core::PriorFactor>(
                   core::X(0), Variable::fromPose2(circlePose(0)),
                   testing::sigmasModel(Eigen::Vector3d::Constant(1e-3))))
               .ok()) {
        return ::testing::AssertionFailure() << "prior";
      }
    } else if (!add(std::make_shared<core::BetweenPose2Factor>(core::X(k - 1), core::X(k), z_odo,
                                                               odo_noise_))) {
      return ::testing::AssertionFailure() << "odometry " << k;
    }
    if (k >= kLoopSpan && k % 5 == 0 &&
        !add(std::make_shared<core::BetweenPose2Factor>(core::X(k - kLoopSpan), core::X(k),
                                                        measure(k - kLoopSpan, k, kLoopSigma),
                                                        loop_noise_))) {
      return ::testing::AssertionFailure() << "loop closure " << k;
    }
    return ::testing::AssertionSuccess();
  }

  // Whitened chi2 per residual dimension of the recent factors still in the
  // window (~1 at the optimum, far more if the window drifted); `dims` of them.
  double recentChi2PerDim(int* dims) const {
    const core::Values window = backend_.estimates();
    double chi2 = 0.0;
    *dims = 0;
    for (const auto& f : recent_) {
      bool present = true;
      for (Key key : f->keys()) present = present && window.contains(key);
      if (!present) continue;
      chi2 += f->chi2(window);
      *dims += f->residualDim();
    }
    return *dims > 0 ? chi2 / *dims : 0.0;
  }

 private:
  inline static const Eigen::Vector3d kOdoSigma{0.02, 0.02, 0.005};
  inline static const Eigen::Vector3d kLoopSigma{0.05, 0.05, 0.01};

  core::Pose2 measure(std::size_t i, std::size_t j, const Eigen::Vector3d& sigma) {
    const core::Pose2 e(sigma.x() * unit_(rng_), sigma.y() * unit_(rng_), sigma.z() * unit_(rng_));
    return circlePose(i).between(circlePose(j)) * e.inverse();
  }
  bool add(core::FactorPtr f) {
    recent_.push_back(f);
    if (recent_.size() > 40) recent_.pop_front();
    return backend_.addFactor(std::move(f)).ok();
  }

  core::Backend& backend_;
  std::mt19937_64 rng_{5};
  std::normal_distribution<double> unit_{0.0, 1.0};
  const core::NoiseModel odo_noise_ = testing::sigmasModel(kOdoSigma);
  const core::NoiseModel loop_noise_ = testing::sigmasModel(kLoopSigma);
  std::deque<core::FactorPtr> recent_;
};

// What MemoryStaysFlatOver20000Poses measures after each update: the solver
// state after 1,000 poses and its maximum from then on, the RSS after 5,000
// poses and its maximum from then on, and the CPU time of updates 1,000-2,000
// and of the last 1,000.
struct FlatMemoryProbe {
  std::size_t bytes_1k = 0, vars_1k = 0, factors_1k = 0, rss_5k = 0, rss_max = 0;
  std::size_t bytes_max = 0, vars_max = 0, factors_max = 0;
  std::vector<double> cpu_early, cpu_late;

  void afterUpdate(const core::Backend& backend, std::size_t k, std::size_t poses, double cpu) {
    if (k >= 1000 && k < 2000) cpu_early.push_back(cpu);
    if (k >= poses - 1000) cpu_late.push_back(cpu);
    if (k + 1 == 1000) {
      bytes_1k = backend.memoryBytes();
      vars_1k = backend.numVariables();
      factors_1k = backend.numFactors();
    }
    if (k + 1 >= 1000) {
      bytes_max = std::max(bytes_max, backend.memoryBytes());
      vars_max = std::max(vars_max, backend.numVariables());
      factors_max = std::max(factors_max, backend.numFactors());
    }
    if (k + 1 == 5000) rss_5k = residentBytes();
    if (k + 1 > 5000 && (k + 1) % 1000 == 0) rss_max = std::max(rss_max, residentBytes());
  }
};

TEST(FixedLag, MemoryStaysFlatOver20000Poses) {
  OMNIMAPPER_SKIP_MEMORY_TEST_UNDER_ASAN();
  constexpr std::size_t kPoses = 20000;
  BackendOptions o;
  o.mode = BackendMode::kFixedLag;
  o.lag = 50;
  o.window_size = 5;
  o.max_iterations_per_update = 3;
  o.retain_marginalized_estimates = false;
  auto backend = makeBackend(o);
  ASSERT_TRUE(backend);

  CircleDrive drive(*backend);
  FlatMemoryProbe probe;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < kPoses; ++k) {
    ASSERT_TRUE(drive.addPose(k));
    const double c0 = threadCpuSeconds();
    backend->update();
    probe.afterUpdate(*backend, k, kPoses, threadCpuSeconds() - c0);
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The window holds the lag, whatever the run length.
  EXPECT_EQ(probe.vars_1k, 50u);
  EXPECT_LE(probe.vars_max, 51u);
  EXPECT_LE(probe.factors_max, 2 * probe.factors_1k);
  EXPECT_LE(probe.bytes_max, 2 * probe.bytes_1k)
      << "memoryBytes " << probe.bytes_1k << " after 1,000 poses";
  EXPECT_LT(backend->memoryBytes(), 2 * probe.bytes_1k);
  // Nothing leaks outside the solver state either. Between 5,000 and 20,000 poses the RSS
  // (after malloc_trim) grew by 0.03 MB here; with retain_marginalized_estimates = true the
  // archive alone makes it 1.8 MB, and a 70-byte leak per update would make it 1 MB.
  const double rss_growth_mb =
      (static_cast<double>(probe.rss_max) - static_cast<double>(probe.rss_5k)) / (1024.0 * 1024.0);
  EXPECT_LT(rss_growth_mb, 1.0) << "RSS " << probe.rss_5k << " -> " << probe.rss_max << " bytes";
  // The cost per update does not grow with the run (CPU time, so load does not matter).
  const double cpu_early_ms = 1e3 * median(probe.cpu_early);
  const double cpu_late_ms = 1e3 * median(probe.cpu_late);
  EXPECT_LT(cpu_late_ms, 3.0 * cpu_early_ms + 0.05);
  // The estimate is still sane: the most recent factors fit to within their noise.
  int recent_dims = 0;
  const double chi2_per_dim = drive.recentChi2PerDim(&recent_dims);
  ASSERT_GT(recent_dims, 90);
  EXPECT_LT(chi2_per_dim, 3.0);
  EXPECT_FALSE(backend->estimate(core::X(0)).has_value());

  RecordProperty("memory_bytes_1k", static_cast<int>(probe.bytes_1k));
  RecordProperty("memory_bytes_max", static_cast<int>(probe.bytes_max));
  RecordProperty("factors_1k", static_cast<int>(probe.factors_1k));
  RecordProperty("factors_max", static_cast<int>(probe.factors_max));
  RecordProperty("rss_5k_bytes", std::to_string(probe.rss_5k));
  RecordProperty("rss_growth_mb", std::to_string(rss_growth_mb));
  RecordProperty("cpu_ms_per_update_early", std::to_string(cpu_early_ms));
  RecordProperty("cpu_ms_per_update_late", std::to_string(cpu_late_ms));
  RecordProperty("recent_chi2_per_dim", std::to_string(chi2_per_dim));
  RecordProperty("total_s", std::to_string(total_s));
}

}  // namespace
}  // namespace omnimapper::backend
