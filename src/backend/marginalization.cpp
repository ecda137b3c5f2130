#include "marginalization.h"

#include <Eigen/Eigenvalues>
#include <map>

namespace omnimapper::backend::internal {

// Marginalisation by the Schur complement of the Gauss-Newton system
// (e.g. Sibley, Matthies, Sukhatme, "Sliding window filter with application to
// planetary landing", JFR 2010, sec. 2.3; Leutenegger et al., "Keyframe-based
// visual-inertial odometry using nonlinear optimization", IJRR 2015, sec. IV-C):
//
//   H = sum J^T J, g = sum J^T r over the factors touching the marginalised set M,
//   H* = H_NN - H_NM H_MM^-1 H_MN,  g* = g_N - H_NM H_MM^-1 g_M,
//
// and the cost of the eliminated part, as a function of the tangent offsets d
// of the blanket N from the linearisation point, is 0.5 d^T H* d + g*^T d + c.
// Writing H* = V L V^T (eigenvalues below a relative floor dropped, so a
// gauge-free H* is handled), the factor e = A d + b with A = L^1/2 V^T and
// b = L^-1/2 V^T g* reproduces that quadratic up to a constant.
// Robust factors enter with their IRLS weight sqrt(rho'(s)) at the
// linearisation point.
namespace {

// Column layout of the system: marginalised keys first, then the blanket, each
// key at its offset with its tangent size.
struct Layout {
  std::map<core::Key, int> offset;
  std::vector<core::Key> order_m, order_n;
  int dim_m = 0, dim_n = 0;
};

Layout layoutOf(const std::vector<const core::Factor*>& factors,
                const std::set<core::Key>& marginalize,
                const std::function<const core::Variable&(core::Key)>& lookup) {
  Layout l;
  for (const core::Factor* f : factors)
    for (core::Key k : f->keys()) {
      if (l.offset.count(k)) continue;
      l.offset[k] = 0;
      (marginalize.count(k) ? l.order_m : l.order_n).push_back(k);
    }
  for (core::Key k : l.order_m) {
    l.offset[k] = l.dim_m;
    l.dim_m += lookup(k).type().tangentDim();
  }
  for (core::Key k : l.order_n) {
    l.offset[k] = l.dim_m + l.dim_n;
    l.dim_n += lookup(k).type().tangentDim();
  }
  return l;
}

// Adds J^T J and J^T r of every factor (IRLS-weighted when robust) into H and g.
core::Status accumulate(const std::vector<const core::Factor*>& factors,
                        const std::function<const core::Variable&(core::Key)>& lookup,
                        const Layout& layout, Eigen::MatrixXd& H, Eigen::VectorXd& g) {
  for (const core::Factor* f : factors) {
    const int m = f->residualDim();
    const auto& keys = f->keys();
    std::vector<const double*> x(keys.size());
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
        keys.size());
    std::vector<double*> jp(keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const core::Variable& v = lookup(keys[k]);
      x[k] = v.data();
      J[k].resize(m, v.type().tangentDim());
      jp[k] = J[k].data();
    }
    Eigen::VectorXd r(m);
    if (!f->evaluate(x.data(), r.data(), jp.data())) {
      return core::Status::Error("marginalisation: factor " + f->typeName() +
                                 " cannot be evaluated at the current estimate");
    }
    if (!f->robustKernel().isNone()) {
      const double w = std::sqrt(std::max(0.0, f->robustKernel().evaluate(r.squaredNorm())[1]));
      r *= w;
      for (auto& j : J) j *= w;
    }
    for (std::size_t a = 0; a < keys.size(); ++a) {
      const int oa = layout.offset.at(keys[a]);
      g.segment(oa, J[a].cols()).noalias() += J[a].transpose() * r;
      for (std::size_t b = 0; b < keys.size(); ++b) {
        const int ob = layout.offset.at(keys[b]);
        H.block(oa, ob, J[a].cols(), J[b].cols()).noalias() += J[a].transpose() * J[b];
      }
    }
  }
  return core::Status::Ok();
}

// H* and g* of the blanket (the first dim_m coordinates eliminated).
void schurComplement(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int dim_m, int dim_n,
                     Eigen::MatrixXd& Hs, Eigen::VectorXd& gs) {
  Hs = H.bottomRightCorner(dim_n, dim_n);
  gs = g.tail(dim_n);
  if (dim_m > 0) {
    // Pseudo-inverse of H_MM through its eigen-decomposition: a marginalised
    // variable the factors do not fully constrain must not blow up the prior.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(dim_m, dim_m));
    const Eigen::VectorXd& ev = es.eigenvalues();
    const double floor = std::max(1e-12, 1e-12 * ev.cwiseAbs().maxCoeff());
    Eigen::VectorXd inv = ev.unaryExpr([floor](double l) { return l > floor ? 1.0 / l : 0.0; });
    const Eigen::MatrixXd Hmm_inv =
        es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd Hnm = H.bottomLeftCorner(dim_n, dim_m);
    Hs.noalias() -= Hnm * Hmm_inv * Hnm.transpose();
    gs.noalias() -= Hnm * Hmm_inv * g.head(dim_m);
  }
  Hs = 0.5 * (Hs + Hs.transpose()).eval();
}

// e = A d + b with A = L^1/2 V^T, b = L^-1/2 V^T g* over the eigenvalues above the floor;
// null when none is.
std::shared_ptr<core::LinearizedFactor> factorFromQuadratic(
    const Eigen::MatrixXd& Hs, const Eigen::VectorXd& gs, const std::vector<core::Key>& order_n,
    const std::function<const core::Variable&(core::Key)>& lookup) {
  const auto dim_n = static_cast<int>(Hs.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double floor = std::max(1e-14, 1e-12 * ev.cwiseAbs().maxCoeff());
  std::vector<int> kept;
  for (int i = 0; i < dim_n; ++i)
    if (ev[i] > floor) kept.push_back(i);
  if (kept.empty()) return nullptr;
  Eigen::MatrixXd A(static_cast<int>(kept.size()), dim_n);
  Eigen::VectorXd b(static_cast<int>(kept.size()));
  for (std::size_t r = 0; r < kept.size(); ++r) {
    const int i = kept[r];
    const double s = std::sqrt(ev[i]);
    A.row(static_cast<int>(r)) = s * es.eigenvectors().col(i).transpose();
    b[static_cast<int>(r)] = es.eigenvectors().col(i).dot(gs) / s;
  }
  std::vector<core::Variable> x0;
  x0.reserve(order_n.size());
  for (core::Key k : order_n) x0.push_back(lookup(k));
  return std::make_shared<core::LinearizedFactor>(order_n, std::move(x0), std::move(A),
                                                  std::move(b));
}

}  // namespace

core::Result<std::shared_ptr<core::LinearizedFactor>> marginalizeOut(
    const std::vector<const core::Factor*>& factors, const std::set<core::Key>& marginalize,
    const std::function<const core::Variable&(core::Key)>& lookup) {
  const Layout layout = layoutOf(factors, marginalize, lookup);
  if (layout.dim_n == 0) return std::shared_ptr<core::LinearizedFactor>();
  const int n = layout.dim_m + layout.dim_n;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  if (core::Status s = accumulate(factors, lookup, layout, H, g); !s.ok()) return s;
  Eigen::MatrixXd Hs;
  Eigen::VectorXd gs;
  schurComplement(H, g, layout.dim_m, layout.dim_n, Hs, gs);
  return factorFromQuadratic(Hs, gs, layout.order_n, lookup);
}

}  // namespace omnimapper::backend::internal
