// FakeBackend: a small dense Gauss-Newton implementation of core::Backend for
// the mapper tests, independent of Ceres. It evaluates factors through the
// core Factor API (whitened residuals and tangent Jacobians), so it solves
// the same problem as the real backend; dense normal equations limit it to a
// few hundred variables. With solve=false, update() only counts calls (for
// the threading tests, where optimisation is irrelevant).
#pragma once

#include <Eigen/Dense>
#include <map>
#include <set>
#include <vector>

#include "omnimapper/core/graph/backend.h"

namespace omnimapper::testing {

class FakeBackend : public core::Backend {
 public:
  explicit FakeBackend(bool solve = true) : solve_(solve) {}

  core::Status addVariable(core::Key key, const core::Variable& initial) override {
    if (values_.contains(key)) return core::Status::Error("duplicate " + key.toString());
    if (!initial.isValid()) return core::Status::Error("invalid value for " + key.toString());
    values_.insert(key, initial);
    return core::Status::Ok();
  }
  bool hasVariable(core::Key key) const override { return values_.contains(key); }
  core::Status setEstimate(core::Key key, const core::Variable& value) override {
    if (!values_.contains(key)) return core::Status::Error("unknown " + key.toString());
    values_.insert(key, value);
    return core::Status::Ok();
  }
  core::Status setConstant(core::Key key, bool constant) override {
    if (!values_.contains(key)) return core::Status::Error("unknown " + key.toString());
    if (constant) {
      constant_.insert(key);
    } else {
      constant_.erase(key);
    }
    return core::Status::Ok();
  }
  core::Result<core::FactorId> addFactor(core::FactorPtr factor) override {
    for (std::size_t k = 0; k < factor->keys().size(); ++k) {
      const core::Variable* v = values_.find(factor->keys()[k]);
      if (v == nullptr) return core::Status::Error("missing key " + factor->keys()[k].toString());
      if (v->type() != factor->variableTypes()[k]) return core::Status::Error("type mismatch");
    }
    const core::FactorId id = next_id_++;
    factors_.emplace(id, std::move(factor));
    ++factors_added_;
    return id;
  }
  bool removeFactor(core::FactorId id) override {
    if (factors_.erase(id) == 0) return false;
    ++factors_removed_;
    return true;
  }

  core::UpdateStats update() override { return solve(); }
  core::UpdateStats optimizeBatch() override {
    core::UpdateStats s = solve();
    s.batch = true;
    return s;
  }

  std::optional<core::Variable> estimate(core::Key key) const override {
    const core::Variable* v = values_.find(key);
    return v ? std::optional<core::Variable>(*v) : std::nullopt;
  }
  core::Values estimates() const override { return values_; }
  core::Result<Eigen::MatrixXd> marginalCovariance(core::Key key) override {
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    std::map<core::Key, int> offset;
    int n = 0;
    linearize(H, g, offset, n);
    auto it = offset.find(key);
    if (it == offset.end()) return core::Status::Error("not optimisable");
    Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
    if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 0.0) {
      return core::Status::Error("rank deficient");
    }
    const int d = values_.at(key).type().tangentDim();
    const Eigen::MatrixXd inv = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
    return Eigen::MatrixXd(inv.block(it->second, it->second, d, d));
  }
  double chi2() const override {
    double s = 0.0;
    for (const auto& [id, f] : factors_) s += f->chi2(values_);
    return s;
  }
  std::size_t numVariables() const override { return values_.size(); }
  std::size_t numFactors() const override { return factors_.size(); }
  std::size_t memoryBytes() const override { return 0; }
  const core::BackendOptions& options() const override { return options_; }

  // Test introspection.
  const std::map<core::FactorId, core::FactorPtr>& factors() const { return factors_; }
  std::size_t updates() const { return updates_; }
  std::size_t factorsAdded() const { return factors_added_; }
  std::size_t factorsRemoved() const { return factors_removed_; }
  bool isConstant(core::Key key) const { return constant_.count(key) > 0; }

 private:
  // H = J^T J and g = J^T r over all factors, for the non-constant variables.
  void linearize(Eigen::MatrixXd& H, Eigen::VectorXd& g, std::map<core::Key, int>& offset,
                 int& n) const {
    n = 0;
    for (const auto& [key, v] : values_) {
      if (constant_.count(key)) continue;
      offset[key] = n;
      n += v.type().tangentDim();
    }
    H.setZero(n, n);
    g.setZero(n);
    for (const auto& [id, f] : factors_) {
      const std::size_t m = f->keys().size();
      std::vector<const double*> x(m);
      std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(m);
      std::vector<double*> jp(m);
      for (std::size_t k = 0; k < m; ++k) {
        x[k] = values_.at(f->keys()[k]).data();
        J[k].resize(f->residualDim(), f->variableTypes()[k].tangentDim());
        jp[k] = J[k].data();
      }
      Eigen::VectorXd r(f->residualDim());
      if (!f->evaluate(x.data(), r.data(), jp.data())) continue;
      for (std::size_t a = 0; a < m; ++a) {
        auto ia = offset.find(f->keys()[a]);
        if (ia == offset.end()) continue;
        g.segment(ia->second, J[a].cols()) += J[a].transpose() * r;
        for (std::size_t b = 0; b < m; ++b) {
          auto ib = offset.find(f->keys()[b]);
          if (ib == offset.end()) continue;
          H.block(ia->second, ib->second, J[a].cols(), J[b].cols()) += J[a].transpose() * J[b];
        }
      }
    }
  }

  core::UpdateStats solve() {
    ++updates_;
    core::UpdateStats s;
    s.initial_cost = 0.5 * chi2();
    s.final_cost = s.initial_cost;
    if (!solve_) {
      s.converged = true;
      return s;
    }
    for (int it = 0; it < 50; ++it) {
      Eigen::MatrixXd H;
      Eigen::VectorXd g;
      std::map<core::Key, int> offset;
      int n = 0;
      linearize(H, g, offset, n);
      if (n == 0) break;
      // A tiny Levenberg damping keeps gauge-free problems solvable; at the
      // optimum it does not move the solution (g = 0).
      H.diagonal().array() += 1e-12;
      const Eigen::VectorXd dx = H.ldlt().solve(-g);
      core::Values next = values_;
      for (const auto& [key, off] : offset) {
        core::Variable& v = next.at(key);
        core::retract(v.type(), v.data(), dx.data() + off, v.data());
      }
      values_ = next;
      s.iterations = it + 1;
      if (dx.lpNorm<Eigen::Infinity>() < 1e-13) {
        s.converged = true;
        break;
      }
    }
    s.final_cost = 0.5 * chi2();
    s.active_variables = values_.size();
    s.active_factors = factors_.size();
    return s;
  }

  bool solve_;
  core::BackendOptions options_;
  core::Values values_;
  std::set<core::Key> constant_;
  std::map<core::FactorId, core::FactorPtr> factors_;
  core::FactorId next_id_ = 0;
  std::size_t updates_ = 0;
  std::size_t factors_added_ = 0;
  std::size_t factors_removed_ = 0;
};

}  // namespace omnimapper::testing
