// Private: the Levenberg-Marquardt solver of the incremental updates.
//
// Why not Ceres for every update: a loop closure in sliding mode activates a
// whole loop (~2,500 poses on M3500) and every ceres::Solve() pays, before the
// first step, a rebuilt ceres::Problem, its preprocessing (a reduced program,
// block Jacobian layout), the symbolic structure of J^T J and CHOLMOD's
// symbolic analysis; measured on M3500 these took ~60 % of a one-iteration
// loop update (docs/benchmarks.md, "Where a loop-closure update goes").
// This solver assembles the Gauss-Newton system H = J^T J, g = J^T r block by
// block straight from the factors into a compressed-column pattern built once
// per solve, and factors it with a simplicial LDL^T under an AMD ordering
// analysed once per solve and reused by every iteration.
//
// Semantics follow Ceres' trust-region LM closely enough that an update keeps
// its meaning (same costs, same stopping rules): cost = 0.5 * sum rho(|r|^2),
// robust kernels through Triggs' correction, Marquardt damping of diag(H),
// function / parameter / gradient tolerances and an iteration cap counting
// rejected steps too.
#pragma once

#include <string>
#include <vector>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::backend::internal {

/// The problem of one solve. Unknown variables are updated in place through
/// `x` (ambient storage, retracted with core::retract); arguments that are not
/// unknowns (variable = -1) are held constant. Pointers must stay valid for
/// the duration of the solve.
struct LmProblem {
  struct Variable {
    double* x = nullptr;
    core::VariableType type;
  };
  struct Arg {
    const double* x = nullptr;
    int variable = -1;  ///< index into `variables`, -1 when held constant
  };
  struct Term {
    const core::Factor* factor = nullptr;
    int first_arg = 0;  ///< the factor's keys() in order, at args[first_arg...]
    int num_args = 0;
  };
  std::vector<Variable> variables;
  std::vector<Arg> args;
  std::vector<Term> terms;
};

struct LmOptions {
  int max_iterations = 10;                  ///< successful + rejected steps, >= 1
  double initial_trust_region_radius = 1e8; ///< damping starts at 1 / radius
  double function_tolerance = 1e-9;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
};

struct LmSummary {
  /// False when the problem could not be evaluated at the initial estimate;
  /// the estimate is then untouched and the caller should use another solver.
  bool usable = true;
  bool converged = false;
  int iterations = 0;  ///< steps tried (successful and rejected)
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::string message;
};

/// Minimises 0.5 * sum rho(|r|^2) over the unknowns of `problem`. Not
/// thread-safe with respect to the variables it updates.
LmSummary solveLevenbergMarquardt(const LmProblem& problem, const LmOptions& options);

}  // namespace omnimapper::backend::internal
