// Google Benchmark kernels: Factor::evaluate() with Jacobians (residual and
// every Jacobian block, whitened) for the factors that dominate pose-graph
// optimisation. One iteration is one evaluate() call; the reported time is
// ns per evaluate. Inputs are fixed random poses (seeded) with a full
// (non-diagonal) information matrix, as loaded from g2o files.
//
//   build-release/benchmarks/factor_benchmark --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/QR>
#include <random>
#include <type_traits>
#include <vector>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"

namespace {

using omnimapper::core::BetweenPoseFactor;
using omnimapper::core::expQuaternion;
using omnimapper::core::Factor;
using omnimapper::core::NoiseModel;
using omnimapper::core::Pose2;
using omnimapper::core::Pose3;
using omnimapper::core::PriorFactor;
using omnimapper::core::Variable;
using omnimapper::core::X;

constexpr int kNumInputs = 64;  // distinct linearisation points cycled through

std::mt19937& rng() {
  static std::mt19937 gen(42);
  return gen;
}
double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}

Pose2 randomPose2() { return Pose2(uniform(-10, 10), uniform(-10, 10), uniform(-3, 3)); }
Pose3 randomPose3() {
  const Eigen::Vector3d phi(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-1.5, 1.5));
  return Pose3(expQuaternion(phi),
               Eigen::Vector3d(uniform(-10, 10), uniform(-10, 10), uniform(-10, 10)));
}

NoiseModel fullNoise(int n) {
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = uniform(-1, 1);
  const Eigen::MatrixXd omega = a * a.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  return *NoiseModel::fromInformation(omega);
}

// Evaluates `factor` at the cycled inputs; each input holds one ambient vector per key.
void runEvaluate(benchmark::State& state, const Factor& factor,
                 const std::vector<std::vector<Variable>>& inputs) {
  const int m = factor.residualDim();
  std::vector<std::vector<double>> jac_storage;
  for (const auto& type : factor.variableTypes()) jac_storage.emplace_back(m * type.tangentDim());
  std::vector<double*> jacobians;
  for (auto& j : jac_storage) jacobians.push_back(j.data());
  std::vector<std::vector<const double*>> params(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i)
    for (const auto& v : inputs[i]) params[i].push_back(v.data());
  std::vector<double> residual(m);
  std::size_t i = 0;
  for (auto _ : state) {
    const bool ok = factor.evaluate(params[i].data(), residual.data(), jacobians.data());
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(residual.data());
    benchmark::DoNotOptimize(jac_storage.back().data());
    benchmark::ClobberMemory();
    i = (i + 1) % params.size();
  }
  state.SetItemsProcessed(state.iterations());
}

Variable variableOf(const Pose2& p) { return Variable::fromPose2(p); }
Variable variableOf(const Pose3& p) { return Variable::fromPose3(p); }

template <class PoseT>
PoseT randomPose() {
  if constexpr (std::is_same_v<PoseT, Pose2>) {
    return randomPose2();
  } else {
    return randomPose3();
  }
}

// A between factor with a full information matrix, evaluated at the cycled
// inputs (x_i, x_i * z * noise).
template <class PoseT>
void runBetween(benchmark::State& state) {
  const PoseT z = randomPose<PoseT>();
  const BetweenPoseFactor<PoseT> factor(X(0), X(1), z, fullNoise(PoseT::kTangentDim));
  std::vector<std::vector<Variable>> inputs;
  for (int k = 0; k < kNumInputs; ++k) {
    const PoseT ti = randomPose<PoseT>();
    inputs.push_back({variableOf(ti), variableOf(ti * z * randomPose<PoseT>())});
  }
  runEvaluate(state, factor, inputs);
}

void BM_BetweenPose2Factor(benchmark::State& state) { runBetween<Pose2>(state); }
BENCHMARK(BM_BetweenPose2Factor);

void BM_BetweenPose3Factor(benchmark::State& state) { runBetween<Pose3>(state); }
BENCHMARK(BM_BetweenPose3Factor);

void BM_PriorFactorPose3(benchmark::State& state) {
  const Pose3 z = randomPose3();
  const PriorFactor factor(X(0), Variable::fromPose3(z), fullNoise(6));
  std::vector<std::vector<Variable>> inputs;
  for (int k = 0; k < kNumInputs; ++k) inputs.push_back({Variable::fromPose3(z * randomPose3())});
  runEvaluate(state, factor, inputs);
}
BENCHMARK(BM_PriorFactorPose3);

}  // namespace

BENCHMARK_MAIN();
