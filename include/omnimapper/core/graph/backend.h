// Backend: the interface every optimiser of the factor graph implements
// (CeresBackend in omnimapper::backend is the reference implementation).
//
// Usage: add variables with initial values, add factors (each gets a
// FactorId), call update() after each batch of new measurements, read
// estimates. Modes (BackendOptions::mode):
//   batch      every update() solves the whole graph;
//   sliding    each update() solves only the active set (new and recent
//              variables, the span of new loop closures, variables whose
//              neighbours moved), everything else held constant; a full
//              batch runs every `batch_every` updates and on optimizeBatch();
//   fixed_lag  like sliding, and variables older than `lag` are marginalised
//              into a linearised prior, so memory per update stays bounded.
// See docs/backend.md for the algorithm and when to choose which.
//
// Thread-safety: a Backend is not thread-safe; the Mapper serialises calls.
// Ownership: the backend shares ownership of the factors it is given.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/values.h"

namespace omnimapper::core {

using FactorId = std::uint64_t;

enum class BackendMode { kBatch, kSliding, kFixedLag };
enum class SolverType { kLevenbergMarquardt, kDogleg };
enum class LinearSolver { kSparseCholesky, kDenseQR, kSparseSchur };

std::string toString(BackendMode mode);
Result<BackendMode> parseBackendMode(const std::string& text);
std::string toString(SolverType solver);
Result<SolverType> parseSolverType(const std::string& text);

struct BackendOptions {
  BackendMode mode = BackendMode::kBatch;
  SolverType solver = SolverType::kLevenbergMarquardt;
  LinearSolver linear_solver = LinearSolver::kSparseCholesky;

  /// Iteration cap of a full batch solve. Range [1, 10000].
  int max_iterations = 100;
  /// Iteration cap of one incremental update (sliding / fixed_lag). Range [1, 1000].
  int max_iterations_per_update = 10;
  /// Initial trust-region radius. A large value starts LM close to
  /// Gauss-Newton, which suits well-initialised pose graphs (6 iterations
  /// instead of 18 on sphere2500). Range (0, 1e16].
  double initial_trust_region_radius = 1e8;
  /// Relative cost decrease below which the solve stops. Range (0, 1).
  double function_tolerance = 1e-9;
  /// Relative step size below which the solve stops. Range (0, 1).
  double parameter_tolerance = 1e-10;
  /// Max-norm of the gradient below which the solve stops. Range (0, 1).
  double gradient_tolerance = 1e-12;
  /// Threads for residual evaluation and linear algebra. Range [1, 64].
  int num_threads = 1;

  // --- sliding and fixed_lag ---
  /// The most recent N pose variables are always active (all variables in a
  /// graph without poses). Range [1, 1e6].
  int window_size = 20;
  /// A variable whose estimate moved more than this (tangent max-norm,
  /// metres or radians) in an update activates its neighbours in the next
  /// update. Range (0, inf).
  double relinearize_threshold = 0.0005;
  /// A factor joining a new pose to one older than the window activates the
  /// poses between them (in insertion order). Range: true/false.
  bool activate_loop_span = true;
  /// ...but only when the loop factor's chi2 at the current estimate exceeds
  /// this many times its residual dimension (a loop the estimate already
  /// satisfies needs no span solve; the window absorbs it). Range [0, inf).
  double loop_span_chi2_per_dim = 3.0;
  /// A full batch solve every K updates; 0 disables. Range [0, 1e9].
  int batch_every = 0;
  /// Catch-up batch: when the total cost per factor (tracked exactly across
  /// window solves) exceeds the last batch's by more than this fraction, the
  /// update runs a full batch. 0 disables. Range [0, inf).
  double auto_batch_tolerance = 0.0;

  // --- fixed_lag ---
  /// Number of most recent pose variables kept; older ones are marginalised,
  /// with every non-pose variable inserted before the oldest pose kept (a
  /// graph without poses keeps the `lag` newest variables). Range [2, 1e7].
  int lag = 200;
  /// Keep the last estimate of marginalised variables for estimates(). Off
  /// for unbounded runs where even that archive must not grow.
  bool retain_marginalized_estimates = true;

  Status validate() const;
};

/// Statistics of one update() or optimizeBatch().
struct UpdateStats {
  double initial_cost = 0.0;  ///< 0.5 * sum of robustified squared residuals, active set
  double final_cost = 0.0;
  int iterations = 0;
  double wall_time_s = 0.0;
  std::size_t active_variables = 0;
  std::size_t active_factors = 0;
  std::size_t marginalized_variables = 0;  ///< in this update
  /// The variables marginalised in this update (fixed_lag), each with its
  /// estimate at that moment -- its final value, since it never changes
  /// again. Filled whether or not retain_marginalized_estimates is set, so a
  /// caller can keep what it needs of them (the Mapper's bounded history).
  std::vector<std::pair<Key, Variable>> marginalized;
  bool batch = false;                      ///< a full batch solve
  bool converged = false;
  std::string message;  ///< the solver's termination message
};

class Backend {
 public:
  virtual ~Backend() = default;

  /// Adds a variable with its initial estimate. Fails for a key already
  /// present or an invalid value (NaN, non-unit quaternion).
  virtual Status addVariable(Key key, const Variable& initial) = 0;
  virtual bool hasVariable(Key key) const = 0;
  /// Overwrites the current estimate (re-initialisation). Type must match.
  virtual Status setEstimate(Key key, const Variable& value) = 0;
  /// Holds a variable constant (g2o's FIX) or releases it.
  virtual Status setConstant(Key key, bool constant) = 0;

  /// Adds a factor; its keys must exist with matching types.
  virtual Result<FactorId> addFactor(FactorPtr factor) = 0;
  /// Removes a factor; false when the id is unknown (or already removed).
  virtual bool removeFactor(FactorId id) = 0;

  /// Optimises as the mode says (see the file comment).
  virtual UpdateStats update() = 0;
  /// A full batch solve over every variable, in any mode.
  virtual UpdateStats optimizeBatch() = 0;

  virtual std::optional<Variable> estimate(Key key) const = 0;
  virtual Values estimates() const = 0;
  /// Estimates of the variables still in the solver, without the archive of
  /// marginalised estimates (fixed_lag): O(window) where estimates() is
  /// O(run). The default is estimates().
  virtual Values activeEstimates() const { return estimates(); }
  /// Marginal covariance of one variable in its tangent space (metres,
  /// radians), at the current estimate. Fails when the graph does not
  /// constrain the variable (rank-deficient information).
  virtual Result<Eigen::MatrixXd> marginalCovariance(Key key) = 0;

  /// Sum over all current factors of |R e|^2 at the current estimate
  /// (no robust kernel; g2o's chi2). Marginalised priors are included.
  virtual double chi2() const = 0;
  virtual std::size_t numVariables() const = 0;
  virtual std::size_t numFactors() const = 0;
  /// Bytes held by the solver state (variables, factors, bookkeeping),
  /// excluding the archive of marginalised estimates.
  virtual std::size_t memoryBytes() const = 0;
  virtual const BackendOptions& options() const = 0;
};

}  // namespace omnimapper::core
