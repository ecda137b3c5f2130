#include "sparse_lm.h"

#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

namespace omnimapper::backend::internal {

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using BlockOfH = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
// Eigen::Index indices: with them the simplicial factorisation recognises the
// natural ordering and factors the matrix in place (with int indices it makes
// two permuted copies per factorisation).
using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, Eigen::Index>;

// Ceres' bounds on the diagonal used for Marquardt damping (min_lm_diagonal,
// max_lm_diagonal): a column the residuals do not see still gets damped.
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
// Ceres' min_relative_decrease: a step is accepted when the actual decrease
// is at least this fraction of the decrease the linear model predicted.
constexpr double kMinRelativeDecrease = 1e-3;
constexpr double kMaxDamping = 1e32;
// A chord step (see solveLevenbergMarquardt) follows a step whose actual
// decrease was at least this fraction of the predicted one.
constexpr double kChordRatio = 0.75;

// The normal equations H dx = -g in a compressed-column pattern over the
// upper block triangle, built once per solve (the active problem's structure
// does not change between iterations). Variables are numbered in a fill-
// reducing order computed on the block graph -- approximate minimum degree
// (Amestoy, Davis & Duff, SIAM J. Matrix Anal. Appl. 17(4), 1996) over
// variables rather than scalars, 9x (2D) to 36x (3D) fewer entries to order
// -- so the factorisation needs no scalar ordering and no permuted copy.
// Block (i, j), i <= j in that order, is stored column by column: scalar
// column c of block column j holds, in row order, every block row i <= j
// adjacent to j, so the block is a column-major matrix with outer stride
// `nnz of the column`.
class NormalEquations {
 public:
  explicit NormalEquations(const LmProblem& p) : p_(p) {
    const int nv = static_cast<int>(p.variables.size());
    // Adjacency of the unknowns, then the elimination order.
    std::vector<std::pair<int, int>> edges;
    for (const LmProblem::Term& t : p.terms) {
      for (int a = 0; a < t.num_args; ++a) {
        const int va = p.args[t.first_arg + a].variable;
        if (va < 0) continue;
        for (int b = a + 1; b < t.num_args; ++b) {
          const int vb = p.args[t.first_arg + b].variable;
          if (vb >= 0) edges.emplace_back(va, vb);
        }
      }
    }
    position_.resize(nv);
    for (int v = 0; v < nv; ++v) position_[v] = v;
    if (nv > 2) {
      std::vector<Eigen::Triplet<double, int>> pattern;
      pattern.reserve(edges.size() + static_cast<std::size_t>(nv));
      for (int v = 0; v < nv; ++v) pattern.emplace_back(v, v, 1.0);
      for (const auto& [a, b] : edges) pattern.emplace_back(std::min(a, b), std::max(a, b), 1.0);
      Eigen::SparseMatrix<double, Eigen::ColMajor, int> graph(nv, nv);
      graph.setFromTriplets(pattern.begin(), pattern.end());
      Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
      Eigen::AMDOrdering<int>()(graph, order);
      // Eigen's orderings return the inverse permutation: entry k is the
      // variable eliminated k-th.
      for (int k = 0; k < nv; ++k) position_[order.indices()[k]] = k;
    }
    // Everything below is indexed by position in the elimination order.
    std::vector<int> dims(nv);
    for (int v = 0; v < nv; ++v) dims[position_[v]] = p.variables[v].type.tangentDim();
    offset_.resize(nv + 1, 0);
    for (int j = 0; j < nv; ++j) offset_[j + 1] = offset_[j] + dims[j];
    n_ = offset_[nv];

    std::vector<std::vector<int>> above(nv);  // block rows i <= j of block column j
    for (int j = 0; j < nv; ++j) above[j].push_back(j);
    for (const auto& [a, b] : edges) {
      const int pa = position_[a], pb = position_[b];
      above[std::max(pa, pb)].push_back(std::min(pa, pb));
    }
    std::vector<int> column_nnz(nv, 0);
    for (int j = 0; j < nv; ++j) {
      std::sort(above[j].begin(), above[j].end());
      above[j].erase(std::unique(above[j].begin(), above[j].end()), above[j].end());
      for (int i : above[j]) column_nnz[j] += dims[i];
    }
    std::vector<int> outer(n_ + 1, 0);
    std::vector<int> inner;
    std::vector<int> col_start(nv);
    for (int j = 0; j < nv; ++j) {
      col_start[j] = static_cast<int>(inner.size());
      for (int c = 0; c < dims[j]; ++c) {
        for (int i : above[j])
          for (int r = 0; r < dims[i]; ++r) inner.push_back(offset_[i] + r);
        outer[offset_[j] + c + 1] = static_cast<int>(inner.size());
      }
    }
    auto blockStart = [&](int i, int j) {  // block (i, j), i <= j, positions
      int rel = 0;
      for (int k : above[j]) {
        if (k == i) break;
        rel += dims[k];
      }
      return col_start[j] + rel;
    };
    stride_ = column_nnz;
    // Where each term's blocks live, one per pair of unknown arguments, in
    // the order linearize() visits them.
    term_first_pair_.reserve(p.terms.size() + 1);
    for (const LmProblem::Term& t : p.terms) {
      term_first_pair_.push_back(static_cast<int>(pair_start_.size()));
      for (int a = 0; a < t.num_args; ++a) {
        const int va = p.args[t.first_arg + a].variable;
        if (va < 0) continue;
        for (int b = a; b < t.num_args; ++b) {
          const int vb = p.args[t.first_arg + b].variable;
          if (vb < 0) continue;
          const int pa = position_[va], pb = position_[vb];
          pair_start_.push_back(blockStart(std::min(pa, pb), std::max(pa, pb)));
        }
      }
    }
    term_first_pair_.push_back(static_cast<int>(pair_start_.size()));
    diag_start_.resize(nv);
    for (int j = 0; j < nv; ++j) diag_start_[j] = blockStart(j, j);

    matrix_.resize(n_, n_);
    matrix_.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), matrix_.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), matrix_.innerIndexPtr());
    h_.assign(inner.size(), 0.0);
    g_.setZero(n_);
    diagonal_.setZero(n_);
  }

  int size() const { return n_; }
  /// Tangent size and first scalar column of unknown `v` (LmProblem index).
  int dim(int v) const { return offset_[position_[v] + 1] - offset_[position_[v]]; }
  int offset(int v) const { return offset_[position_[v]]; }
  const Eigen::VectorXd& gradient() const { return g_; }
  const Eigen::VectorXd& diagonal() const { return diagonal_; }

  // Evaluates every term at the current estimate and assembles H and g.
  // Returns false when a factor cannot be evaluated; `cost` gets 0.5 sum rho.
  bool linearize(double* cost) {
    std::fill(h_.begin(), h_.end(), 0.0);
    g_.setZero();
    double total = 0.0;
    const double* x[64];
    double* jac[64];
    for (std::size_t ti = 0; ti < p_.terms.size(); ++ti) {
      const LmProblem::Term& t = p_.terms[ti];
      const core::Factor& f = *t.factor;
      const int m = f.residualDim();
      if (t.num_args > 64) return false;
      std::size_t need = 0;
      for (int a = 0; a < t.num_args; ++a) {
        const int v = p_.args[t.first_arg + a].variable;
        if (v >= 0) need += static_cast<std::size_t>(m * dim(v));
      }
      if (scratch_.size() < need) scratch_.resize(need);
      if (residual_.size() < static_cast<std::size_t>(m)) residual_.resize(m);
      std::size_t at = 0;
      for (int a = 0; a < t.num_args; ++a) {
        const LmProblem::Arg& arg = p_.args[t.first_arg + a];
        x[a] = arg.x;
        jac[a] = nullptr;
        if (arg.variable >= 0) {
          jac[a] = scratch_.data() + at;
          at += static_cast<std::size_t>(m * dim(arg.variable));
        }
      }
      if (!f.evaluate(x, residual_.data(), jac)) return false;
      Eigen::Map<Eigen::VectorXd> r(residual_.data(), m);
      const double s = r.squaredNorm();
      if (!std::isfinite(s)) return false;
      double sqrt_rho1 = 1.0, alpha_over_s = 0.0, residual_scale = 1.0;
      if (f.robustKernel().isNone()) {
        total += 0.5 * s;
      } else {
        // Triggs et al., "Bundle Adjustment -- A Modern Synthesis" (2000),
        // Sec. 4.3: with rho' > 0 the robust cost's Gauss-Newton model is the
        // plain one of a rescaled residual and Jacobian. alpha solves
        // 0.5 alpha^2 - alpha = rho'' s / rho'; only the rho'' > 0 branch has
        // a real root, otherwise the plain sqrt(rho') reweighting is used.
        const auto rho = f.robustKernel().evaluate(s);
        total += 0.5 * rho[0];
        if (!(rho[1] > 0.0)) continue;  // the term has no gradient here
        sqrt_rho1 = std::sqrt(rho[1]);
        residual_scale = sqrt_rho1;
        if (s > 0.0 && rho[2] > 0.0) {
          const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * s * rho[2] / rho[1]);
          residual_scale = sqrt_rho1 / (1.0 - alpha);
          alpha_over_s = alpha / s;
        }
      }
      for (int a = 0; a < t.num_args; ++a) {
        if (jac[a] == nullptr) continue;
        Eigen::Map<RowMajor> J(jac[a], m, dim(p_.args[t.first_arg + a].variable));
        if (alpha_over_s != 0.0) {
          const Eigen::RowVectorXd rtj = r.transpose() * J;
          J -= alpha_over_s * r * rtj;
        }
        if (sqrt_rho1 != 1.0) J *= sqrt_rho1;
      }
      if (residual_scale != 1.0) r *= residual_scale;
      int pair = term_first_pair_[ti];
      for (int a = 0; a < t.num_args; ++a) {
        const int va = p_.args[t.first_arg + a].variable;
        if (va < 0) continue;
        Eigen::Map<const RowMajor> Ja(jac[a], m, dim(va));
        g_.segment(offset(va), dim(va)).noalias() += Ja.transpose() * r;
        for (int b = a; b < t.num_args; ++b) {
          const int vb = p_.args[t.first_arg + b].variable;
          if (vb < 0) continue;
          Eigen::Map<const RowMajor> Jb(jac[b], m, dim(vb));
          // Block (row, col) of the upper triangle, row before col in the order.
          const bool a_first = position_[va] <= position_[vb];
          const int row = a_first ? va : vb, col = a_first ? vb : va;
          BlockOfH block(h_.data() + pair_start_[pair], dim(row), dim(col),
                         Eigen::OuterStride<>(stride_[position_[col]]));
          if (a_first) {
            block.noalias() += Ja.transpose() * Jb;
          } else {
            block.noalias() += Jb.transpose() * Ja;
          }
          ++pair;
        }
      }
    }
    for (int j = 0; j < static_cast<int>(p_.variables.size()); ++j) {
      for (int c = 0; c < offset_[j + 1] - offset_[j]; ++c) {
        const double d = h_[diag_start_[j] + c * stride_[j] + c];
        diagonal_[offset_[j] + c] = std::clamp(d, kMinDiagonal, kMaxDiagonal);
      }
    }
    *cost = total;
    return true;
  }

  /// delta^T H delta (undamped H; the pattern's upper triangle is the matrix).
  double quadraticForm(const Eigen::VectorXd& delta) const {
    double total = 0.0;
    const auto* outer = matrix_.outerIndexPtr();
    const auto* inner = matrix_.innerIndexPtr();
    for (Eigen::Index k = 0; k < n_; ++k) {
      for (auto q = outer[k]; q < outer[k + 1]; ++q) {
        const auto i = inner[q];
        if (i > k) continue;  // below the diagonal inside a diagonal block: not stored
        total += (i == k ? 1.0 : 2.0) * h_[q] * delta[i] * delta[k];
      }
    }
    return total;
  }

  // H + damping * diag(H) (clamped), ready for the factorisation.
  Matrix& damped(double damping) {
    std::copy(h_.begin(), h_.end(), matrix_.valuePtr());
    for (int j = 0; j < static_cast<int>(p_.variables.size()); ++j)
      for (int c = 0; c < offset_[j + 1] - offset_[j]; ++c)
        matrix_.valuePtr()[diag_start_[j] + c * stride_[j] + c] += damping * diagonal_[offset_[j] + c];
    return matrix_;
  }

 private:
  const LmProblem& p_;
  int n_ = 0;
  // Indexed by position in the elimination order unless said otherwise.
  std::vector<int> position_;         // LmProblem variable -> position
  std::vector<int> offset_;           // first scalar column; offset_[nv] = n
  std::vector<int> stride_;           // nnz of each scalar column of the block column
  std::vector<int> diag_start_;       // value index of the diagonal block
  std::vector<int> term_first_pair_;  // per term, into pair_start_
  std::vector<int> pair_start_;       // value index of each term's blocks
  std::vector<double> h_;             // undamped values of H, in the pattern
  Matrix matrix_;
  Eigen::VectorXd g_, diagonal_;
  std::vector<double> scratch_, residual_;
};

// The factorisation of the damped normal equations: the symbolic analysis
// once per solve, a numeric factorisation per step. The matrix arrives in a
// fill-reducing order already (NormalEquations), so it is factored as is.
// Simplicial, not supernodal: measured on the incremental replays of M3500
// and sphere2500, CHOLMOD's supernodal factorisation of the same ordered
// matrix cost 1.15x (M3500) and 1.65x (sphere2500) the CPU time (its dense
// kernels do not pay off on the small fronts of a pose graph's loop span).
class Factorization {
 public:
  bool analyze(Matrix& a) {
    ldlt_.analyzePattern(a);
    return ldlt_.info() == Eigen::Success;
  }
  bool factorize(Matrix& a) {
    ldlt_.factorize(a);
    return ldlt_.info() == Eigen::Success;
  }
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* x) {
    *x = ldlt_.solve(rhs);
    return x->allFinite();
  }

 private:
  // Stored as the upper triangle, already in a fill-reducing order.
  Eigen::SimplicialLDLT<Matrix, Eigen::Upper, Eigen::NaturalOrdering<Eigen::Index>> ldlt_;
};

// 0.5 * sum rho(|r|^2) at the current estimate; false when a term fails.
bool evaluateCost(const LmProblem& p, double* cost) {
  double total = 0.0;
  const double* x[64];
  std::vector<double> r;
  for (const LmProblem::Term& t : p.terms) {
    if (t.num_args > 64) return false;
    for (int a = 0; a < t.num_args; ++a) x[a] = p.args[t.first_arg + a].x;
    r.resize(static_cast<std::size_t>(t.factor->residualDim()));
    if (!t.factor->evaluate(x, r.data(), nullptr)) return false;
    const double s = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size())).squaredNorm();
    total += 0.5 * (t.factor->robustKernel().isNone() ? s : t.factor->robustKernel().evaluate(s)[0]);
  }
  if (!std::isfinite(total)) return false;
  *cost = total;
  return true;
}

}  // namespace

LmSummary solveLevenbergMarquardt(const LmProblem& p, const LmOptions& o) {
  LmSummary summary;
  NormalEquations system(p);
  double cost = 0.0;
  if (!system.linearize(&cost)) {
    summary.usable = false;
    summary.message = "a factor could not be evaluated at the initial estimate";
    return summary;
  }
  summary.initial_cost = summary.final_cost = cost;
  if (system.size() == 0 || system.gradient().lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
    summary.converged = true;
    summary.message = "gradient tolerance reached at the initial estimate";
    return summary;
  }

  // The ambient size of all unknowns, to save and restore the estimate.
  std::vector<double> saved;
  double x_norm_sq = 0.0;
  for (const auto& v : p.variables)
    for (int k = 0; k < v.type.ambientDim(); ++k) x_norm_sq += v.x[k] * v.x[k];

  // Already in a fill-reducing order, stored as the upper triangle: Eigen then
  // factors the matrix in place, without a permuted copy.
  Factorization factorization;
  if (!factorization.analyze(system.damped(0.0))) {
    summary.usable = false;
    summary.message = "the symbolic analysis of the normal equations failed";
    return summary;
  }
  // Marquardt's damping mu = 1 / trust-region radius, adapted by Nielsen's
  // rule (Madsen, Nielsen & Tingleff, "Methods for non-linear least squares
  // problems", 2004, eq. 3.16): shrink by max(1/3, 1 - (2 rho - 1)^3) after a
  // good step, grow by a doubling factor after each rejected one.
  double damping = 1.0 / o.initial_trust_region_radius;
  double growth = 2.0;
  bool chord = false;
  Eigen::VectorXd delta;
  double step[core::kMaxVariableDim];
  summary.message = "iteration cap reached";
  while (summary.iterations < o.max_iterations) {
    ++summary.iterations;
    // A chord step reuses the last factorisation with the new gradient
    // (Kelley, "Solving Nonlinear Equations with Newton's Method", SIAM 2003,
    // Sec. 2.3: the chord method). Near the optimum of a pose graph H barely
    // changes between steps, so the step that only confirms convergence --
    // often the last of an update -- costs a back-substitution instead of a
    // factorisation. It is taken only after a freshly factored step whose
    // model predicted the decrease well; a rejected one is retried fresh.
    bool solved = chord ? factorization.solve(-system.gradient(), &delta)
                        : factorization.factorize(system.damped(damping)) &&
                              factorization.solve(-system.gradient(), &delta);
    if (solved) {
      if (delta.norm() <= o.parameter_tolerance * (std::sqrt(x_norm_sq) + o.parameter_tolerance)) {
        summary.converged = true;
        summary.message = "parameter tolerance reached";
        break;
      }
      // The decrease the Gauss-Newton model at the current point predicts.
      const double model_decrease =
          -system.gradient().dot(delta) - 0.5 * system.quadraticForm(delta);
      saved.clear();
      for (std::size_t v = 0; v < p.variables.size(); ++v) {
        const auto& var = p.variables[v];
        saved.insert(saved.end(), var.x, var.x + var.type.ambientDim());
        for (int k = 0; k < var.type.tangentDim(); ++k) step[k] = delta[system.offset(static_cast<int>(v)) + k];
        core::retract(var.type, saved.data() + saved.size() - var.type.ambientDim(), step, var.x);
      }
      double new_cost = 0.0;
      const bool valid = evaluateCost(p, &new_cost);
      const double rho = valid && model_decrease > 0.0 ? (cost - new_cost) / model_decrease : -1.0;
      if (valid && new_cost < cost && rho > kMinRelativeDecrease) {
        const double relative = (cost - new_cost) / cost;
        cost = new_cost;
        x_norm_sq = 0.0;
        for (const auto& v : p.variables)
          for (int k = 0; k < v.type.ambientDim(); ++k) x_norm_sq += v.x[k] * v.x[k];
        damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        damping = std::max(damping, 1.0 / kMaxDamping);
        growth = 2.0;
        if (relative <= o.function_tolerance) {
          summary.converged = true;
          summary.message = "function tolerance reached";
          break;
        }
        double relinearized = 0.0;
        if (!system.linearize(&relinearized)) {
          summary.message = "a factor could not be linearised after an accepted step";
          break;
        }
        if (system.gradient().lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
          summary.converged = true;
          summary.message = "gradient tolerance reached";
          break;
        }
        // At most one chord step in a row: chord steps converge only
        // linearly, and each fresh factorisation restores Newton's rate.
        chord = !chord && rho > kChordRatio;
        continue;
      }
      // Rejected: back to the saved estimate.
      std::size_t at = 0;
      for (const auto& var : p.variables) {
        std::copy(saved.begin() + static_cast<std::ptrdiff_t>(at),
                  saved.begin() + static_cast<std::ptrdiff_t>(at + var.type.ambientDim()), var.x);
        at += static_cast<std::size_t>(var.type.ambientDim());
      }
    }
    if (chord) {
      chord = false;  // the old factorisation was the problem, not the damping
      continue;
    }
    damping *= growth;
    growth *= 2.0;
    if (damping > kMaxDamping) {
      summary.message = "damping exceeded its bound; no step decreases the cost";
      break;
    }
  }
  summary.final_cost = cost;
  return summary;
}

}  // namespace omnimapper::backend::internal
