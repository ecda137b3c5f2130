#include "omnimapper/backend/ceres_backend.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <set>
#include <unordered_map>
#include <map>
#include <unordered_set>

#include <spdlog/spdlog.h>

#include "ceres_adapters.h"
#include "marginalization.h"
#include "sparse_lm.h"

namespace omnimapper::backend {

using core::FactorId;
using core::FactorPtr;
using core::Key;
using core::Result;
using core::Status;
using core::UpdateStats;
using core::Variable;

namespace {

struct VarSlot {
  Key key;
  Variable value;               // ambient storage handed to Ceres (stable address)
  bool constant = false;        // user-held constant (FIX)
  bool is_pose = false;
  std::uint64_t pose_index = 0; // insertion order among poses
  std::uint64_t order = 0;      // insertion order among all variables
  std::vector<FactorId> factors;
  bool is_new = true;           // not yet optimised
  bool wake = false;            // a neighbour moved past the threshold
  int column = -1;              // unknown index during a sparse-LM solve, else -1
};

struct FactorSlot {
  FactorPtr factor;
  std::unique_ptr<internal::FactorCostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<VarSlot*> vars;
  bool is_new = true;
  bool anchors = false;  // fixes the gauge (a unary factor or a full-rank prior)
  bool in_solve = false; // collected into the current sparse-LM problem
};

// A factor that fixes the gauge of what it touches: a unary factor (prior,
// GPS), or a marginalisation prior whose information kept full rank.
bool anchorsGauge(const core::Factor& f) {
  if (f.keys().size() == 1) return true;
  if (const auto* lin = dynamic_cast<const core::LinearizedFactor*>(&f)) {
    return lin->A().rows() >= lin->A().cols();
  }
  return false;
}

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

class CeresBackend final : public core::Backend {
 public:
  explicit CeresBackend(const core::BackendOptions& options) : options_(options) {}

  Status addVariable(Key key, const Variable& initial) override {
    if (vars_.count(key)) return Status::Error("variable " + key.toString() + " already exists");
    if (!initial.isValid()) {
      return Status::Error("variable " + key.toString() + " (" + initial.type().name() +
                           ") has an invalid initial value (NaN/Inf or non-unit quaternion)");
    }
    auto slot = std::make_unique<VarSlot>();
    slot->key = key;
    slot->value = initial;
    slot->is_pose = initial.type().isPose();
    slot->order = next_order_++;
    if (slot->is_pose) {
      slot->pose_index = next_pose_index_++;
      pose_order_.push_back(key);
    } else {
      nonpose_order_.push_back(key);
    }
    vars_.emplace(key, std::move(slot));
    pending_.push_back(key);  // is_new
    return Status::Ok();
  }

  bool hasVariable(Key key) const override { return vars_.count(key) > 0; }

  Status setEstimate(Key key, const Variable& value) override {
    auto it = vars_.find(key);
    if (it == vars_.end()) return Status::Error("setEstimate: unknown variable " + key.toString());
    if (it->second->value.type() != value.type() || !value.isValid()) {
      return Status::Error("setEstimate: " + key.toString() + " needs a valid " +
                           it->second->value.type().name());
    }
    // Copy into the existing storage: its address is what Ceres problems hold.
    it->second->value.mutableValue() = value.value();
    return Status::Ok();
  }

  Status setConstant(Key key, bool constant) override {
    auto it = vars_.find(key);
    if (it == vars_.end()) return Status::Error("setConstant: unknown variable " + key.toString());
    it->second->constant = constant;
    return Status::Ok();
  }

  Result<FactorId> addFactor(FactorPtr factor) override {
    if (!factor) return Status::Error("addFactor: null factor");
    FactorSlot slot;
    const auto& keys = factor->keys();
    for (std::size_t k = 0; k < keys.size(); ++k) {
      auto it = vars_.find(keys[k]);
      if (it == vars_.end()) {
        return Status::Error("addFactor(" + factor->typeName() + "): unknown variable " +
                             keys[k].toString());
      }
      if (it->second->value.type() != factor->variableTypes()[k]) {
        return Status::Error("addFactor(" + factor->typeName() + "): variable " + keys[k].toString() +
                             " is a " + it->second->value.type().name() + ", the factor expects " +
                             factor->variableTypes()[k].name());
      }
      if (std::find(slot.vars.begin(), slot.vars.end(), it->second.get()) != slot.vars.end()) {
        return Status::Error("addFactor(" + factor->typeName() + "): variable " + keys[k].toString() +
                             " appears twice");
      }
      slot.vars.push_back(it->second.get());
    }
    const FactorId id = next_factor_id_++;
    slot.cost = std::make_unique<internal::FactorCostFunction>(factor);
    if (!factor->robustKernel().isNone()) slot.loss = std::make_unique<internal::KernelLoss>(factor->robustKernel());
    slot.factor = std::move(factor);
    for (VarSlot* v : slot.vars) v->factors.push_back(id);
    slot.anchors = anchorsGauge(*slot.factor);
    if (slot.anchors) ++num_anchors_;
    new_factors_.push_back(id);
    factors_.emplace(id, std::move(slot));
    return id;
  }

  bool removeFactor(FactorId id) override {
    auto it = factors_.find(id);
    if (it == factors_.end()) return false;
    for (VarSlot* v : it->second.vars) {
      auto& f = v->factors;
      f.erase(std::remove(f.begin(), f.end(), id), f.end());
      // The variables lose a constraint: let them re-settle in the next update.
      markPending(v, true);
    }
    if (it->second.anchors) --num_anchors_;
    if (!it->second.is_new) tracked_cost_ -= factorCost(it->second);
    factors_.erase(it);
    return true;
  }

  UpdateStats update() override {
    ++update_count_;
    UpdateStats stats;
    if (options_.mode == core::BackendMode::kBatch ||
        (options_.batch_every > 0 && update_count_ % static_cast<std::uint64_t>(options_.batch_every) == 0)) {
      stats = optimizeBatch();
    } else {
      // The cost of the new factors at the current estimate: the only part of
      // the tracked total the active problem's initial cost does not already hold.
      double new_cost = 0.0;
      for (FactorId id : new_factors_) {
        auto it = factors_.find(id);
        if (it != factors_.end()) new_cost += factorCost(it->second);
      }
      // Absorb first (docs/config.md, backend.loop_span_chi2_per_dim): the
      // window solve runs before any loop span. Only when it cannot absorb a
      // new long loop -- the loop still violated afterwards, or the window
      // paid more than the threshold to take it -- is the span activated and
      // solved. On torus3D, where almost every pose closes a loop with the
      // previous ring and the last rings with the first, the span of such a
      // loop is the whole graph while the window alone absorbs it; a loop
      // that drift made inconsistent (M3500's) still gets its span.
      std::vector<FactorId> loops = longLoops();
      // A loop the estimate already satisfies (loop_span_chi2_per_dim) needs no span.
      loops.erase(std::remove_if(loops.begin(), loops.end(),
                                 [this](FactorId id) { return !loopNeedsSpan(factors_.at(id), options_.loop_span_chi2_per_dim); }),
                  loops.end());
      int loop_dims = 0;
      for (FactorId id : loops) loop_dims += factors_.at(id).factor->residualDim();
      const std::vector<VarSlot*> window = activeSet();
      stats = solve(window, options_.max_iterations_per_update, false);
      // Factors outside the active problem only touch constant variables, so
      // their cost is unchanged: the total moves by exactly the active change.
      tracked_cost_ += new_cost - stats.initial_cost + stats.final_cost;
      if (!loops.empty()) {
        // What taking the new factors cost the window: its final cost minus
        // the old factors' cost before the solve (chi2 units: twice the cost).
        // Absorbed means no more than a consistent measurement costs at the
        // optimum: chi2 at most its dimension, for the loop and for the
        // window's bill (measured: a looser 3x per dimension left MIT 4 %
        // above its optimum after the last update, 1x left it at 0.02 %).
        const double paid = 2.0 * (stats.final_cost - stats.initial_cost + new_cost);
        bool absorbed = paid <= loop_dims;
        for (FactorId id : loops) absorbed = absorbed && !loopNeedsSpan(factors_.at(id), 1.0);
        if (!absorbed) {
          const UpdateStats span = solve(withLoopSpans(window, loops), options_.max_iterations_per_update, false);
          tracked_cost_ += span.final_cost - span.initial_cost;
          stats.final_cost = span.final_cost;
          stats.iterations += span.iterations;
          stats.wall_time_s += span.wall_time_s;
          stats.active_variables = span.active_variables;
          stats.active_factors = span.active_factors;
          stats.converged = span.converged;
          stats.message = span.message;
        }
      }
      if (needsCatchUpBatch()) {
        const UpdateStats batch = optimizeBatch();
        stats.final_cost = batch.final_cost;
        stats.iterations += batch.iterations;
        stats.wall_time_s += batch.wall_time_s;
        stats.active_variables = batch.active_variables;
        stats.active_factors = batch.active_factors;
        stats.batch = true;
      }
    }
    if (options_.mode == core::BackendMode::kFixedLag) {
      const auto t0 = std::chrono::steady_clock::now();
      stats.marginalized_variables = marginalizeOld(stats.marginalized);
      if (stats.marginalized_variables > 0) tracked_cost_ = totalCost();
      stats.wall_time_s += seconds(t0, std::chrono::steady_clock::now());
    }
    return stats;
  }

  UpdateStats optimizeBatch() override {
    UpdateStats stats = solve(allVariables(), options_.max_iterations, true);
    tracked_cost_ = stats.final_cost;
    batch_cost_ = stats.final_cost;
    batch_factors_ = factors_.size();
    return stats;
  }

  std::optional<Variable> estimate(Key key) const override {
    auto it = vars_.find(key);
    if (it != vars_.end()) return it->second->value;
    auto at = archive_.find(key);
    if (at != archive_.end()) return at->second;
    return std::nullopt;
  }

  core::Values estimates() const override {
    core::Values values;
    for (const auto& [k, v] : archive_) values.insert(k, v);
    for (const auto& [k, v] : vars_) values.insert(k, v->value);
    return values;
  }

  core::Values activeEstimates() const override {
    core::Values values;
    for (const auto& [k, v] : vars_) values.insert(k, v->value);
    return values;
  }

  Result<Eigen::MatrixXd> marginalCovariance(Key key) override {
    auto it = vars_.find(key);
    if (it == vars_.end()) return Status::Error("marginalCovariance: unknown variable " + key.toString());
    if (it->second->factors.empty()) {
      return Status::Error("marginalCovariance: no factor constrains " + key.toString());
    }
    // Only the connected component of the key: Ceres' covariance needs a
    // full-rank Jacobian, so an unconstrained variable elsewhere in the graph
    // must not make this one fail (and the smaller problem is cheaper).
    std::vector<VarSlot*> component;
    std::unordered_set<VarSlot*> seen = {it->second.get()};
    std::unordered_set<FactorId> factor_ids;
    std::vector<VarSlot*> stack = {it->second.get()};
    while (!stack.empty()) {
      VarSlot* v = stack.back();
      stack.pop_back();
      component.push_back(v);
      for (FactorId id : v->factors) {
        if (!factor_ids.insert(id).second) continue;
        for (VarSlot* u : factors_.at(id).vars)
          if (seen.insert(u).second) stack.push_back(u);
      }
    }
    ceres::Problem problem(problemOptions());
    for (VarSlot* v : component) addParameter(problem, v);
    bool anchored = false;
    for (FactorId id : factor_ids) {
      addResidual(problem, factors_.at(id));
      anchored = anchored || factors_.at(id).anchors;
    }
    if (!anchored) {
      // Solves fix the gauge only in a graph without any anchor (a pose graph
      // file); a free component in an anchored graph has no absolute covariance.
      bool has_constant = false;
      for (VarSlot* v : component) has_constant = has_constant || v->constant;
      if (num_anchors_ > 0 && !has_constant) {
        return Status::Error("marginalCovariance: " + key.toString() +
                             " is not anchored (no prior or fixed variable in its part of the graph)");
      }
      fixGaugeOf(problem, component);
    }
    double* block = it->second->value.data();
    if (problem.IsParameterBlockConstant(block)) {
      return Status::Error("marginalCovariance: " + key.toString() + " is held constant");
    }
    ceres::Covariance::Options copts;
    copts.algorithm_type = ceres::SPARSE_QR;
    copts.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    copts.num_threads = options_.num_threads;
    ceres::Covariance covariance(copts);
    std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
    if (!covariance.Compute(blocks, &problem)) {
      return Status::Error("marginalCovariance: the information of " + key.toString() +
                           " is rank deficient (not constrained by the graph)");
    }
    const int n = it->second->value.type().tangentDim();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(n, n);
    covariance.GetCovarianceBlockInTangentSpace(block, block, cov.data());
    return Eigen::MatrixXd(cov);
  }

  double chi2() const override {
    double total = 0.0;
    std::vector<const double*> x;
    for (const auto& [id, f] : factors_) {
      x.clear();
      for (const VarSlot* v : f.vars) x.push_back(v->value.data());
      total += f.factor->chi2(x.data());
    }
    return total;
  }

  std::size_t numVariables() const override { return vars_.size(); }
  std::size_t numFactors() const override { return factors_.size(); }

  std::size_t memoryBytes() const override {
    std::size_t bytes = sizeof(*this) + (pose_order_.size() + nonpose_order_.size()) * sizeof(Key);
    for (const auto& [k, v] : vars_) {
      bytes += sizeof(VarSlot) + 64 /* map node */ + v->value.value().size() * sizeof(double) +
               v->factors.capacity() * sizeof(FactorId);
    }
    for (const auto& [id, f] : factors_) {
      bytes += sizeof(FactorSlot) + 64 + sizeof(internal::FactorCostFunction) +
               f.vars.capacity() * sizeof(VarSlot*);
      // The factor object itself (noise model and measurement dominate).
      const int m = f.factor->residualDim();
      bytes += 128 + static_cast<std::size_t>(m * m) * sizeof(double);
      if (const auto* lin = dynamic_cast<const core::LinearizedFactor*>(f.factor.get())) {
        bytes += static_cast<std::size_t>(lin->A().size() + lin->b().size()) * sizeof(double);
      }
    }
    bytes += new_factors_.capacity() * sizeof(FactorId);
    return bytes;
  }

  const core::BackendOptions& options() const override { return options_; }

 private:
  ceres::Problem::Options problemOptions() const {
    ceres::Problem::Options o;
    // The backend owns cost functions, losses and manifolds across updates.
    o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    // addFactor already checked keys, sizes and duplicates.
    o.disable_all_safety_checks = true;
    return o;
  }

  void addParameter(ceres::Problem& problem, VarSlot* v) const {
    const auto& type = v->value.type();
    problem.AddParameterBlock(v->value.data(), type.ambientDim(), internal::manifoldFor(type));
    if (v->constant) problem.SetParameterBlockConstant(v->value.data());
  }

  void addResidual(ceres::Problem& problem, FactorSlot& f) const {
    double* blocks[16];
    std::vector<double*> heap;
    double** ptrs = blocks;
    if (f.vars.size() > 16) {
      heap.resize(f.vars.size());
      ptrs = heap.data();
    }
    for (std::size_t k = 0; k < f.vars.size(); ++k) ptrs[k] = f.vars[k]->value.data();
    problem.AddResidualBlock(f.cost.get(), f.loss.get(), ptrs, static_cast<int>(f.vars.size()));
  }

  std::vector<VarSlot*> allVariables() const {
    std::vector<VarSlot*> all;
    all.reserve(vars_.size());
    for (const auto& [k, v] : vars_) all.push_back(v.get());
    return all;
  }

  // The active set of an incremental update (docs/backend.md, "Sliding re-linearisation").
  std::vector<VarSlot*> activeSet() {
    std::unordered_set<VarSlot*> active;
    // 1. Variables touched by the new factors, and new variables.
    for (FactorId id : new_factors_) {
      auto it = factors_.find(id);
      if (it == factors_.end()) continue;
      for (VarSlot* v : it->second.vars) active.insert(v);
    }
    // (pending_ holds every new or woken variable: no scan of the whole graph.)
    for (Key k : pending_) {
      auto it = vars_.find(k);
      if (it != vars_.end() && (it->second->is_new || it->second->wake)) active.insert(it->second.get());
    }
    // 2. The most recent window_size poses.
    const std::size_t n = pose_order_.size();
    const std::size_t window = static_cast<std::size_t>(options_.window_size);
    for (std::size_t i = n > window ? n - window : 0; i < n; ++i) active.insert(vars_.at(pose_order_[i]).get());
    if (n == 0) {
      // A graph without poses: the window counts all variables, as the lag does.
      const std::size_t m = nonpose_order_.size();
      for (std::size_t i = m > window ? m - window : 0; i < m; ++i)
        active.insert(vars_.at(nonpose_order_[i]).get());
    }
    // In insertion order: the set's own order follows the slots' addresses,
    // and the parameter block order decides Ceres' elimination order, so
    // the result would depend on what the heap held before (its last bits
    // differed between two identical runs in one process).
    std::vector<VarSlot*> ordered(active.begin(), active.end());
    std::sort(ordered.begin(), ordered.end(),
              [](const VarSlot* a, const VarSlot* b) { return a->order < b->order; });
    return ordered;
  }

  // The new factors joining poses further apart (in insertion order) than the
  // window: loop closures whose span an update may have to activate.
  std::vector<FactorId> longLoops() const {
    std::vector<FactorId> loops;
    if (!options_.activate_loop_span || pose_order_.empty()) return loops;
    const std::uint64_t window = static_cast<std::uint64_t>(options_.window_size);
    for (FactorId id : new_factors_) {
      auto it = factors_.find(id);
      if (it == factors_.end()) continue;
      std::uint64_t lo = UINT64_MAX, hi = 0;
      for (const VarSlot* v : it->second.vars)
        if (v->is_pose) {
          lo = std::min(lo, v->pose_index);
          hi = std::max(hi, v->pose_index);
        }
      if (lo != UINT64_MAX && hi - lo > window) loops.push_back(id);
    }
    return loops;
  }

  // `active` plus the span of each loop: every pose between its two ends, so
  // the correction spreads along the loop. In insertion order (activeSet()).
  std::vector<VarSlot*> withLoopSpans(const std::vector<VarSlot*>& active,
                                      const std::vector<FactorId>& loops) {
    std::unordered_set<VarSlot*> set(active.begin(), active.end());
    const std::uint64_t first_index = vars_.at(pose_order_.front())->pose_index;
    for (FactorId id : loops) {
      std::uint64_t lo = UINT64_MAX, hi = 0;
      for (const VarSlot* v : factors_.at(id).vars)
        if (v->is_pose) {
          lo = std::min(lo, v->pose_index);
          hi = std::max(hi, v->pose_index);
        }
      for (std::uint64_t p = std::max(lo, first_index); p <= hi; ++p)
        set.insert(vars_.at(pose_order_[p - first_index]).get());
    }
    std::vector<VarSlot*> ordered(set.begin(), set.end());
    std::sort(ordered.begin(), ordered.end(),
              [](const VarSlot* a, const VarSlot* b) { return a->order < b->order; });
    return ordered;
  }

  // 0.5 * rho(|r|^2) of one factor at the current estimate: Ceres' cost of it.
  double factorCost(const FactorSlot& f) const {
    std::vector<const double*> x;
    x.reserve(f.vars.size());
    for (const VarSlot* v : f.vars) x.push_back(v->value.data());
    const double s = f.factor->chi2(x.data());
    return 0.5 * (f.factor->robustKernel().isNone() ? s : f.factor->robustKernel().evaluate(s)[0]);
  }

  double totalCost() const {
    double total = 0.0;
    for (const auto& [id, f] : factors_) total += factorCost(f);
    return total;
  }

  // Catch-up batch (docs/backend.md): the window solves leave old variables
  // fixed, so inconsistency that small loop closures bring accumulates in the
  // tracked total cost. When the cost per factor exceeds the last batch's by
  // more than auto_batch_tolerance, one batch solve brings the estimate back
  // to the optimum. Before the first batch, the baseline is set by a batch as
  // soon as the graph holds any factor.
  bool needsCatchUpBatch() const {
    if (options_.auto_batch_tolerance <= 0.0 || factors_.empty()) return false;
    if (batch_factors_ == 0) return true;
    const double expected = batch_cost_ * static_cast<double>(factors_.size()) /
                            static_cast<double>(batch_factors_);
    return tracked_cost_ > (1.0 + options_.auto_batch_tolerance) * expected;
  }

  // A loop closure the current estimate already satisfies needs no span
  // solve: the window absorbs it. Only an inconsistent one pays for the loop.
  bool loopNeedsSpan(const FactorSlot& f, double chi2_per_dim) const {
    std::vector<const double*> x;
    for (const VarSlot* v : f.vars) x.push_back(v->value.data());
    return f.factor->chi2(x.data()) > chi2_per_dim * f.factor->residualDim();
  }

  // Holds the oldest pose constant when nothing else anchors the problem
  // (no constant block and no unary factor), so the normal equations are not
  // singular along the gauge directions.
  void fixGaugeIfNeeded(ceres::Problem& problem, const std::vector<VarSlot*>& vars) const {
    if (num_anchors_ > 0) return;
    fixGaugeOf(problem, vars);
  }

  void fixGaugeOf(ceres::Problem& problem, const std::vector<VarSlot*>& vars) const {
    VarSlot* oldest = nullptr;
    for (VarSlot* v : vars) {
      if (problem.IsParameterBlockConstant(v->value.data())) return;
      if (v->is_pose && (oldest == nullptr || v->pose_index < oldest->pose_index)) oldest = v;
    }
    if (oldest != nullptr) problem.SetParameterBlockConstant(oldest->value.data());
  }

  // Window and loop-span solves run on the backend's own sparse LM
  // (sparse_lm.h: no per-solve problem rebuild, preprocessing or repeated
  // symbolic analysis); the options it does not implement keep Ceres.
  bool usesSparseLm(bool batch) const {
    return !batch && options_.solver == core::SolverType::kLevenbergMarquardt &&
           options_.linear_solver == core::LinearSolver::kSparseCholesky;
  }

  // The sparse-LM form of solve(): the active variables are the unknowns, the
  // other variables of their factors are held constant. Returns nullopt when
  // the problem cannot be evaluated at the current estimate (Ceres then runs).
  std::optional<UpdateStats> solveSparseLm(const std::vector<VarSlot*>& active, int max_iterations) {
    const auto t0 = std::chrono::steady_clock::now();
    UpdateStats stats;
    internal::LmProblem problem;
    problem.variables.reserve(active.size());
    bool has_constant = false;
    for (VarSlot* v : active) {
      if (v->constant) {
        has_constant = true;
        v->column = -1;
        continue;
      }
      v->column = static_cast<int>(problem.variables.size());
      problem.variables.push_back({v->value.data(), v->value.type()});
    }
    std::vector<FactorSlot*> terms;
    for (VarSlot* v : active) {
      for (FactorId id : v->factors) {
        FactorSlot& f = factors_.at(id);
        if (f.in_solve) continue;
        f.in_solve = true;
        terms.push_back(&f);
      }
    }
    problem.terms.reserve(terms.size());
    for (FactorSlot* f : terms) {
      f->in_solve = false;
      problem.terms.push_back({f->factor.get(), static_cast<int>(problem.args.size()),
                               static_cast<int>(f->vars.size())});
      for (VarSlot* u : f->vars) {
        // column is -1 outside this solve: a boundary variable is held constant.
        has_constant = has_constant || u->column < 0;
        problem.args.push_back({u->value.data(), u->column});
      }
    }
    stats.active_variables = active.size();
    stats.active_factors = terms.size();
    if (!terms.empty() && num_anchors_ == 0 && !has_constant) {
      // The gauge, as fixGaugeIfNeeded() does for Ceres: hold the oldest pose.
      VarSlot* oldest = nullptr;
      for (VarSlot* v : active)
        if (v->is_pose && v->column >= 0 && (oldest == nullptr || v->pose_index < oldest->pose_index)) oldest = v;
      if (oldest != nullptr) {
        const int dropped = oldest->column;
        problem.variables.erase(problem.variables.begin() + dropped);
        for (VarSlot* v : active)
          if (v->column > dropped) --v->column;
        oldest->column = -1;
        for (auto& arg : problem.args) {
          if (arg.variable == dropped) arg.variable = -1;
          else if (arg.variable > dropped) --arg.variable;
        }
      }
    }
    for (VarSlot* v : active) v->column = -1;
    if (terms.empty()) {
      finishUpdate(active, {});
      stats.converged = true;
      stats.wall_time_s = seconds(t0, std::chrono::steady_clock::now());
      return stats;
    }
    std::vector<Eigen::VectorXd> before;
    before.reserve(active.size());
    for (VarSlot* v : active) before.push_back(v->value.value());

    internal::LmOptions lm;
    lm.max_iterations = max_iterations;
    lm.initial_trust_region_radius = options_.initial_trust_region_radius;
    lm.function_tolerance = options_.function_tolerance;
    lm.parameter_tolerance = options_.parameter_tolerance;
    lm.gradient_tolerance = options_.gradient_tolerance;
    const internal::LmSummary summary = internal::solveLevenbergMarquardt(problem, lm);
    if (!summary.usable) return std::nullopt;
    stats.initial_cost = summary.initial_cost;
    stats.final_cost = summary.final_cost;
    stats.iterations = summary.iterations;
    stats.converged = summary.converged;
    stats.message = summary.message;
    finishUpdate(active, before);
    stats.wall_time_s = seconds(t0, std::chrono::steady_clock::now());
    if (spdlog::should_log(spdlog::level::debug)) {
      spdlog::debug("sparse LM update: {} active variables ({} solved), {} factors, {} iterations, "
                    "cost {:.6g} -> {:.6g}, {:.3f} ms ({})",
                    active.size(), problem.variables.size(), terms.size(), summary.iterations,
                    summary.initial_cost, summary.final_cost, 1e3 * stats.wall_time_s, summary.message);
    }
    return stats;
  }

  UpdateStats solve(const std::vector<VarSlot*>& active, int max_iterations, bool batch) {
    if (usesSparseLm(batch)) {
      if (auto stats = solveSparseLm(active, max_iterations)) return *stats;
    }
    const auto t0 = std::chrono::steady_clock::now();
    UpdateStats stats;
    stats.batch = batch;
    // Build a problem that holds only the active variables, every factor
    // touching them, and the other variables of those factors as constants.
    ceres::Problem problem(problemOptions());
    std::unordered_set<VarSlot*> active_set(active.begin(), active.end());
    std::unordered_set<FactorId> added;
    std::vector<VarSlot*> in_problem(active.begin(), active.end());
    for (VarSlot* v : active) addParameter(problem, v);
    for (VarSlot* v : active) {
      for (FactorId id : v->factors) {
        if (!added.insert(id).second) continue;
        FactorSlot& f = factors_.at(id);
        for (VarSlot* u : f.vars) {
          if (active_set.count(u) || problem.HasParameterBlock(u->value.data())) continue;
          addParameter(problem, u);
          problem.SetParameterBlockConstant(u->value.data());
          in_problem.push_back(u);
        }
        addResidual(problem, f);
      }
    }
    stats.active_variables = active.size();
    stats.active_factors = added.size();
    if (added.empty()) {
      finishUpdate(active, {});
      stats.converged = true;
      stats.wall_time_s = seconds(t0, std::chrono::steady_clock::now());
      return stats;
    }
    fixGaugeIfNeeded(problem, in_problem);

    // Remember the pre-solve values to detect variables that moved.
    std::vector<Eigen::VectorXd> before;
    if (!batch) {
      before.reserve(active.size());
      for (VarSlot* v : active) before.push_back(v->value.value());
    }

    ceres::Solver::Options so;
    so.linear_solver_type = options_.linear_solver == core::LinearSolver::kDenseQR ? ceres::DENSE_QR
                            : options_.linear_solver == core::LinearSolver::kSparseSchur
                                ? ceres::SPARSE_SCHUR
                                : ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.trust_region_strategy_type =
        options_.solver == core::SolverType::kDogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
    so.initial_trust_region_radius = options_.initial_trust_region_radius;
    so.max_num_iterations = max_iterations;
    so.function_tolerance = options_.function_tolerance;
    so.parameter_tolerance = options_.parameter_tolerance;
    so.gradient_tolerance = options_.gradient_tolerance;
    so.num_threads = options_.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (spdlog::should_log(spdlog::level::debug)) spdlog::debug("{}", summary.FullReport());

    stats.initial_cost = summary.initial_cost;
    stats.final_cost = summary.final_cost;
    stats.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    stats.converged = summary.termination_type == ceres::CONVERGENCE;
    stats.message = summary.message;
    finishUpdate(active, before);
    stats.wall_time_s = seconds(t0, std::chrono::steady_clock::now());
    return stats;
  }

  // Flags a variable woken and remembers it for the next active set.
  void markPending(VarSlot* v, bool wake) {
    if (!v->is_new && !v->wake) pending_.push_back(v->key);
    v->wake = v->wake || wake;
  }

  // Clears the "new" flags and propagates the wake-up of neighbours of the
  // variables that moved more than relinearize_threshold (in tangent max-norm).
  void finishUpdate(const std::vector<VarSlot*>& active, const std::vector<Eigen::VectorXd>& before) {
    // Only the new factors and the pending variables carry flags to clear:
    // an update costs what its active set costs, not what the graph holds.
    for (FactorId id : new_factors_) {
      auto it = factors_.find(id);
      if (it != factors_.end()) it->second.is_new = false;
    }
    new_factors_.clear();
    for (VarSlot* v : active) {
      v->is_new = false;
      v->wake = false;
    }
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [this](Key k) {
                                    auto it = vars_.find(k);
                                    return it == vars_.end() || !(it->second->is_new || it->second->wake);
                                  }),
                   pending_.end());
    if (before.empty()) return;
    double delta[core::kMaxVariableDim];
    for (std::size_t i = 0; i < active.size(); ++i) {
      VarSlot* v = active[i];
      const auto& type = v->value.type();
      core::localCoordinates(type, before[i].data(), v->value.data(), delta);
      double moved = 0.0;
      for (int d = 0; d < type.tangentDim(); ++d) moved = std::max(moved, std::abs(delta[d]));
      if (moved <= options_.relinearize_threshold) continue;
      for (FactorId id : v->factors)
        for (VarSlot* u : factors_.at(id).vars)
          if (u != v) markPending(u, true);
    }
  }

  // Fixed-lag: marginalise the poses older than the lag (and the non-pose
  // variables that only they constrain) into one linearised prior.
  std::size_t marginalizeOld(std::vector<std::pair<Key, Variable>>& marginalized) {
    const std::size_t lag = static_cast<std::size_t>(options_.lag);
    std::set<Key> drop;
    if (pose_order_.empty()) {
      // No poses: the lag applies to all variables in insertion order.
      while (nonpose_order_.size() > lag) {
        drop.insert(nonpose_order_.front());
        nonpose_order_.pop_front();
      }
    } else {
      while (pose_order_.size() > lag) {
        drop.insert(pose_order_.front());
        pose_order_.pop_front();
      }
      if (drop.empty()) return 0;
      // Non-pose variables (velocities, biases, landmarks) inserted before the
      // oldest pose kept belong to the marginalised past too; a chain of them
      // would otherwise keep each other alive forever.
      const std::uint64_t oldest_kept = vars_.at(pose_order_.front())->order;
      while (!nonpose_order_.empty() && vars_.at(nonpose_order_.front())->order < oldest_kept) {
        drop.insert(nonpose_order_.front());
        nonpose_order_.pop_front();
      }
    }
    if (drop.empty()) return 0;
    std::set<FactorId> fm;
    for (Key k : drop)
      for (FactorId id : vars_.at(k)->factors) fm.insert(id);
    std::vector<const core::Factor*> factors;
    for (FactorId id : fm) factors.push_back(factors_.at(id).factor.get());
    auto lookup = [this](Key k) -> const Variable& { return vars_.at(k)->value; };
    auto prior = internal::marginalizeOut(factors, drop, lookup);
    if (!prior.ok()) {
      spdlog::warn("fixed-lag: {}; the old variables are dropped without a prior", prior.error());
    }
    for (FactorId id : fm) removeFactor(id);
    for (Key k : drop) {
      const Variable& last = vars_.at(k)->value;
      marginalized.emplace_back(k, last);
      if (options_.retain_marginalized_estimates) archive_.insert_or_assign(k, last);
      vars_.erase(k);
    }
    if (prior.ok() && *prior) {
      auto id = addFactor(*prior);
      if (id.ok()) {
        // The prior is not "new information" to re-solve for.
        new_factors_.erase(std::remove(new_factors_.begin(), new_factors_.end(), *id), new_factors_.end());
        factors_.at(*id).is_new = false;
      }
    }
    // If nothing anchors the window any more (the prior removed the gauge only
    // approximately), fixGaugeIfNeeded() handles it at the next solve.
    return drop.size();
  }

  core::BackendOptions options_;
  std::unordered_map<Key, std::unique_ptr<VarSlot>> vars_;
  std::unordered_map<FactorId, FactorSlot> factors_;
  std::deque<Key> pose_order_;
  std::map<Key, Variable> archive_;
  std::vector<FactorId> new_factors_;
  std::vector<Key> pending_;  // variables that may be new or woken (superset; see activeSet)
  std::uint64_t next_pose_index_ = 0;
  std::uint64_t next_order_ = 0;
  FactorId next_factor_id_ = 1;
  std::uint64_t update_count_ = 0;
  std::size_t num_anchors_ = 0;  // factors that fix the gauge (see anchorsGauge)
  std::deque<Key> nonpose_order_; // non-pose variables in insertion order (fixed lag)
  double tracked_cost_ = 0.0;     // 0.5 * sum rho over all factors, kept exact per update
  double batch_cost_ = 0.0;       // cost after the last batch solve
  std::size_t batch_factors_ = 0; // number of factors at the last batch solve
};

}  // namespace

core::Result<std::unique_ptr<core::Backend>> createCeresBackend(const core::BackendOptions& options) {
  if (Status s = options.validate(); !s.ok()) return s;
  return std::unique_ptr<core::Backend>(std::make_unique<CeresBackend>(options));
}

}  // namespace omnimapper::backend
