#include "omnimapper/core/graph/pose_graph.h"

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

#include "omnimapper/core/base/check.h"
#include "omnimapper/core/graph/between_factor.h"

namespace omnimapper::core {

namespace {

int informationSize(int dimension) { return dimension == 2 ? 3 : 6; }

std::string edgeName(std::size_t index, const PoseGraphEdge& e) {
  return "edge " + std::to_string(index) + " (" + std::to_string(e.from) + " -> " +
         std::to_string(e.to) + ")";
}

// The structural invariants every algorithm below relies on; a graph read by io::readGraphFile
// always satisfies them, a hand-built one may not.
Status checkGraph(const PoseGraph& graph) {
  if (graph.dimension != 2 && graph.dimension != 3) {
    return Status::Error("pose graph dimension must be 2 or 3, got " +
                         std::to_string(graph.dimension));
  }
  const int n = informationSize(graph.dimension);
  for (std::size_t i = 0; i < graph.edges.size(); ++i) {
    const PoseGraphEdge& e = graph.edges[i];
    if (e.information.rows() != n || e.information.cols() != n) {
      return Status::Error(
          edgeName(i, e) + ": information matrix is " + std::to_string(e.information.rows()) + "x" +
          std::to_string(e.information.cols()) + ", expected " + std::to_string(n) + "x" +
          std::to_string(n) + " for a " + std::to_string(graph.dimension) + "D graph");
    }
  }
  const VariableKind kind = graph.dimension == 2 ? VariableKind::kPose2 : VariableKind::kPose3;
  for (const auto& [key, v] : graph.initial) {
    if (key.chr() == 'x' && v.type().kind != kind) {
      return Status::Error("initial value of " + key.toString() + " is a " + v.type().name() +
                           ", expected a " + (graph.dimension == 2 ? "Pose2" : "Pose3"));
    }
  }
  return Status::Ok();
}

// Vertices as dense indices 0..n-1 in id order, with a CSR list of incident edges.
struct Topology {
  std::vector<std::uint64_t> ids;
  std::vector<int> edge_from;  ///< dense index of each edge's endpoints
  std::vector<int> edge_to;
  std::vector<int> offsets;  ///< incident edges of v: incident[offsets[v] .. offsets[v+1])
  std::vector<int> incident;

  explicit Topology(const PoseGraph& graph) : ids(graph.vertexIds()) {
    const std::size_t m = graph.edges.size();
    edge_from.resize(m);
    edge_to.resize(m);
    offsets.assign(ids.size() + 1, 0);
    for (std::size_t e = 0; e < m; ++e) {
      edge_from[e] = indexOf(graph.edges[e].from);
      edge_to[e] = indexOf(graph.edges[e].to);
      ++offsets[static_cast<std::size_t>(edge_from[e]) + 1];
      ++offsets[static_cast<std::size_t>(edge_to[e]) + 1];
    }
    for (std::size_t v = 0; v < ids.size(); ++v) {
      offsets[v + 1] += offsets[v];
    }
    incident.resize(2 * m);
    std::vector<int> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t e = 0; e < m; ++e) {
      incident[static_cast<std::size_t>(fill[static_cast<std::size_t>(edge_from[e])]++)] =
          static_cast<int>(e);
      incident[static_cast<std::size_t>(fill[static_cast<std::size_t>(edge_to[e])]++)] =
          static_cast<int>(e);
    }
  }

  int size() const { return static_cast<int>(ids.size()); }
  int indexOf(std::uint64_t id) const {
    return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  }
  int other(int e, int v) const {
    const auto k = static_cast<std::size_t>(e);
    return edge_from[k] == v ? edge_to[k] : edge_from[k];
  }
};

Status unreachableError(const Topology& topo, const std::vector<char>& reached,
                        const std::string& from) {
  std::vector<std::uint64_t> missing;
  for (int v = 0; v < topo.size(); ++v) {
    if (!reached[static_cast<std::size_t>(v)]) {
      missing.push_back(topo.ids[static_cast<std::size_t>(v)]);
    }
  }
  std::string list;
  for (std::size_t k = 0; k < missing.size() && k < 5; ++k) {
    list += (k == 0 ? "" : ", ") + std::to_string(missing[k]);
  }
  if (missing.size() > 5) {
    list += ", ...";
  }
  return Status::Error("vertex " + std::to_string(missing.front()) + " is not connected to " +
                       from + " (" + std::to_string(missing.size()) +
                       " unreachable vertices: " + list + "); the graph must be connected");
}

Pose2 identityOr(const Values& values, Key key, const Pose2*) {
  const Variable* v = values.find(key);
  return v != nullptr ? v->pose2() : Pose2();
}
Pose3 identityOr(const Values& values, Key key, const Pose3*) {
  const Variable* v = values.find(key);
  return v != nullptr ? v->pose3() : Pose3();
}

// ---- chordal relaxation ---------------------------------------------------------------------
//
// Carlone, Tron, Daniilidis, Dellaert, "Initialization techniques for 3D SLAM: a survey on
// rotation estimation and its use in pose graph optimization", ICRA 2015, Sec. III-B
// (chordal relaxation). The relative rotation constraint R_j = R_i Z_ij is linear in
// the entries of the rotations, so dropping the SO(n) constraint turns
//     min sum_ij w_ij || R_j - R_i Z_ij ||_F^2
// into a sparse linear least-squares problem, solved here through its normal equations with
// the anchored rotations moved to the right-hand side. Each estimate is then projected back
// onto SO(n) (the nearest rotation in the Frobenius norm, by SVD).
//
// Unknown layout. Write the constraint as Y_j = M_ij Y_i with
//   2D: Y = (cos theta, sin theta)^T (the first column of R, which determines R), M = R(Z_ij);
//   3D: Y = R^T (3x3), M = Z_ij^T, since R_j^T = Z_ij^T R_i^T.
// In 3D the three columns of Y (the rows of R) decouple and share one system matrix, so the
// 3N x 3N matrix is factored once and solved for three right-hand sides (instead of one
// 9N x 9N system with three identical diagonal blocks).
//
// Weights. Only their ratios matter within each solve. Rotation: the 2D weight is the
// information of theta, Omega(2,2); the 3D weight follows SE-Sync's isotropic reduction
// (Rosen et al., "SE-Sync", IJRR 2019, the conversion of g2o information matrices that its
// benchmarks use) kappa = 3 / trace(Omega_RR^-1), the precision of an isotropic noise with
// the same mean variance, which gives an edge with one poorly known axis less weight than the
// mean of the diagonal would. (Omega_RR weighs g2o's quaternion
// vector part, about half the angle; the constant factor cancels.) Translation: with the
// rotations fixed, the g2o translation error is t_E = Q^T (t_j - t_i - R_i t_ij) with
// Q = R_i Z_ij, so the full block Omega_tt applies as W = Q Omega_tt Q^T to the world-frame
// residual t_j - t_i - R_i t_ij. That is the translational part of the chi2 exactly, with the
// rotation errors (and Omega's rotation-translation cross terms) taken as zero.

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;

struct Anchors {
  std::vector<int> unknown;  ///< block index per vertex, -1 when the vertex is anchored
  int num_unknowns = 0;
};

// One linear measurement Y_to = M Y_from + c between B x C blocks, weighted by W (symmetric
// positive semi-definite, B x B).
template <int B, int C>
struct LinearEdge {
  Eigen::Matrix<double, B, B> m;
  Eigen::Matrix<double, B, B> w;
  Eigen::Matrix<double, B, C> c;
};

// Fill-reducing ordering of a matrix made of dense B x B blocks: AMD on the graph of the
// blocks (one node per vertex instead of B scalar nodes), expanded so that each block's rows
// stay together. Ordering the compressed graph is what block-aware solvers do; here it cut
// the chordal time on city10000 by about a quarter with the same result.
// Eigen calls it with the full symmetric matrix and expects the inverse permutation that its
// own AMDOrdering returns, which is what expanding AMD's output blockwise gives.
template <int B>
struct BlockAmdOrdering {
  template <typename MatrixType>
  void operator()(const MatrixType& full,
                  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>& perm) const {
    const int n = static_cast<int>(full.cols()) / B;
    Triplets blocks;
    blocks.reserve(static_cast<std::size_t>(full.nonZeros() / (B * B) + 1));
    for (int j = 0; j < n; ++j) {
      for (typename MatrixType::InnerIterator it(full, Eigen::Index{B} * j); it; ++it) {
        if (it.row() % B == 0) {
          blocks.emplace_back(static_cast<int>(it.row()) / B, j, 1.0);
        }
      }
    }
    SparseMatrix pattern(n, n);
    pattern.setFromTriplets(blocks.begin(), blocks.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> block_perm;
    Eigen::AMDOrdering<int>()(pattern, block_perm);
    perm.resize(Eigen::Index{B} * n);
    for (int i = 0; i < n; ++i) {
      for (int r = 0; r < B; ++r) {
        perm.indices()[B * i + r] = B * block_perm.indices()[i] + r;
      }
    }
  }
};

// Solves the weighted linear least-squares problems of both chordal steps through their
// normal equations, min sum_e |Y_to - M Y_from - c|^2_W over the free blocks, anchored blocks
// moved to the right-hand side. The gradient in Y_from is M^T W M Y_from - M^T W (Y_to - c),
// in Y_to it is W Y_to - W (M Y_from + c).
//
// Both steps have the same sparsity pattern (one B x B block per free vertex and per edge
// between free vertices), so the fill-reducing ordering (AMD) and the symbolic factorisation
// are computed once and reused; only the lower triangle is assembled (SimplicialLDLT reads
// that), with the diagonal blocks summed densely per vertex first. Together this cut the
// time on city10000 by about a third compared with two independent full assemblies.
template <int B>
class NormalEquations {
 public:
  using BlockB = Eigen::Matrix<double, B, B>;

  NormalEquations(const Topology& topo, const Anchors& anchors, const std::vector<char>& use)
      : topo_(topo), anchors_(anchors), use_(use) {}

  /// `values` holds the anchored blocks on input and every block on output.
  template <int C>
  Status solve(const std::vector<LinearEdge<B, C>>& edges, const char* what,
               std::vector<Eigen::Matrix<double, B, C>>& values) {
    const int n = anchors_.num_unknowns;
    if (n == 0) {
      return Status::Ok();
    }
    std::vector<BlockB> diagonal(static_cast<std::size_t>(n), BlockB::Zero());
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(offset(n), C);
    triplets_.clear();
    triplets_.reserve(static_cast<std::size_t>(B * B) * edges.size() +
                      static_cast<std::size_t>(B * (B + 1) / 2 * n));
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (!use_[e]) {
        continue;
      }
      const auto i = static_cast<std::size_t>(topo_.edge_from[e]);
      const auto j = static_cast<std::size_t>(topo_.edge_to[e]);
      const int ui = anchors_.unknown[i], uj = anchors_.unknown[j];
      const LinearEdge<B, C>& le = edges[e];
      const BlockB mtw = le.m.transpose() * le.w;
      if (ui >= 0) {
        diagonal[static_cast<std::size_t>(ui)] += mtw * le.m;
        rhs.middleRows(offset(ui), B) -= mtw * le.c;
      }
      if (uj >= 0) {
        diagonal[static_cast<std::size_t>(uj)] += le.w;
        rhs.middleRows(offset(uj), B) += le.w * le.c;
      }
      if (ui >= 0 && uj >= 0) {
        // Block (uj, ui) is -W M; block (ui, uj) is its transpose. Keep the one below the
        // diagonal.
        if (uj > ui) {
          addBlock(uj, ui, BlockB(-le.w * le.m));
        } else {
          addBlock(ui, uj, BlockB(-mtw));
        }
      } else if (ui >= 0) {
        rhs.middleRows(offset(ui), B) += mtw * values[j];
      } else if (uj >= 0) {
        rhs.middleRows(offset(uj), B) += le.w * le.m * values[i];
      }
    }
    for (int u = 0; u < n; ++u) {
      for (int c = 0; c < B; ++c) {
        for (int r = c; r < B; ++r) {
          triplets_.emplace_back(B * u + r, B * u + c, diagonal[static_cast<std::size_t>(u)](r, c));
        }
      }
    }
    SparseMatrix h(offset(n), offset(n));
    h.setFromTriplets(triplets_.begin(), triplets_.end());
    if (!analyzed_) {
      ldlt_.analyzePattern(h);
      analyzed_ = true;
    }
    ldlt_.factorize(h);
    if (ldlt_.info() != Eigen::Success) {
      return Status::Error(std::string("chordal initialisation: the ") + what +
                           " normal equations could not be factored (a singular information "
                           "block?)");
    }
    const Eigen::MatrixXd y = ldlt_.solve(rhs);
    if (ldlt_.info() != Eigen::Success || !y.allFinite()) {
      return Status::Error(std::string("chordal initialisation: the ") + what +
                           " solve failed (singular or ill-conditioned normal equations)");
    }
    for (std::size_t v = 0; v < values.size(); ++v) {
      const int u = anchors_.unknown[v];
      if (u >= 0) {
        values[v] = y.middleRows(offset(u), B);
      }
    }
    return Status::Ok();
  }

 private:
  // The first scalar row of block u.
  static Eigen::Index offset(int u) { return Eigen::Index{B} * u; }

  void addBlock(int row, int col, const BlockB& m) {
    for (int r = 0; r < B; ++r) {
      for (int c = 0; c < B; ++c) {
        triplets_.emplace_back(B * row + r, B * col + c, m(r, c));
      }
    }
  }

  const Topology& topo_;
  const Anchors& anchors_;
  const std::vector<char>& use_;
  Triplets triplets_;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, BlockAmdOrdering<B>> ldlt_;
  bool analyzed_ = false;
};

// The nearest rotation in the Frobenius norm: U diag(1, 1, det(U V^T)) V^T.
Eigen::Matrix3d projectToSO3(const Eigen::Matrix3d& a) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// Anchors are the FIXed vertices, or the smallest id when nothing is fixed. Every connected
// component needs one, otherwise its normal equations are singular.
Result<Anchors> chooseAnchors(const PoseGraph& graph, const Topology& topo) {
  const auto n = static_cast<std::size_t>(topo.size());
  std::vector<int> anchored;
  for (std::uint64_t id : graph.fixed) {
    const int v = topo.indexOf(id);
    if (v < topo.size() && topo.ids[static_cast<std::size_t>(v)] == id) {
      anchored.push_back(v);
    }
  }
  const std::string from =
      anchored.empty() ? "vertex " + std::to_string(topo.ids.front()) : "any fixed vertex";
  if (anchored.empty()) {
    anchored.push_back(0);
  }
  std::vector<char> reached(n, 0);
  std::deque<int> queue;
  for (int v : anchored) {
    reached[static_cast<std::size_t>(v)] = 1;
    queue.push_back(v);
  }
  while (!queue.empty()) {
    const int u = queue.front();
    queue.pop_front();
    for (int k = topo.offsets[static_cast<std::size_t>(u)];
         k < topo.offsets[static_cast<std::size_t>(u) + 1]; ++k) {
      const int v = topo.other(topo.incident[static_cast<std::size_t>(k)], u);
      if (!reached[static_cast<std::size_t>(v)]) {
        reached[static_cast<std::size_t>(v)] = 1;
        queue.push_back(v);
      }
    }
  }
  if (std::find(reached.begin(), reached.end(), 0) != reached.end()) {
    return unreachableError(topo, reached, from);
  }
  Anchors a;
  a.unknown.assign(n, 0);
  for (int v : anchored) {
    a.unknown[static_cast<std::size_t>(v)] = -1;
  }
  for (int& u : a.unknown) {
    if (u == 0) {
      u = a.num_unknowns++;
    }
  }
  return a;
}

template <int D>
using MatD = Eigen::Matrix<double, D, D>;
template <int D>
using VecD = Eigen::Matrix<double, D, 1>;

// The edge's measurement as the pose of dimension D (Pose2 or Pose3).
template <int D>
const auto& measured(const PoseGraphEdge& e) {
  if constexpr (D == 2) {
    return e.z2;
  } else {
    return e.z3;
  }
}

// Step 1 (rotations). Returns R_v for every vertex; anchored entries are kept.
template <int D>
Status solveRotations(const PoseGraph& graph, const Anchors& anchors, const std::vector<char>& use,
                      NormalEquations<D>& system, std::vector<MatD<D>>& rotations) {
  const std::size_t m = graph.edges.size();
  constexpr int kC = D == 2 ? 1 : 3;
  std::vector<LinearEdge<D, kC>> edges(m);
  for (std::size_t e = 0; e < m; ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    if (!use[e]) {
      continue;
    }
    double w;
    if constexpr (D == 2) {
      w = edge.information(2, 2);
    } else {
      const Eigen::Matrix3d omega_rr = edge.information.bottomRightCorner<3, 3>();
      Eigen::LLT<Eigen::Matrix3d> llt(omega_rr);
      w = llt.info() == Eigen::Success ? 3.0 / llt.solve(Eigen::Matrix3d::Identity()).trace() : 0.0;
    }
    if (!(w > 0.0) || !std::isfinite(w)) {
      return Status::Error("chordal initialisation: " + edgeName(e, edge) +
                           ": the rotation block of the information matrix is not positive "
                           "definite");
    }
    const MatD<D> z = measured<D>(edge).rotationMatrix();
    edges[e].w = w * MatD<D>::Identity();
    edges[e].c.setZero();
    // 2D: (c, s)_j = R(z) (c, s)_i; 3D: R_j^T = Z^T R_i^T.
    edges[e].m = D == 2 ? z : MatD<D>(z.transpose());
  }
  std::vector<Eigen::Matrix<double, D, kC>> y(rotations.size());
  for (std::size_t v = 0; v < rotations.size(); ++v) {
    if constexpr (D == 2) {
      y[v] = rotations[v].col(0);
    } else {
      y[v] = rotations[v].transpose();
    }
  }
  if (Status s = system.template solve<kC>(edges, "rotation", y); !s.ok()) {
    return s;
  }
  for (std::size_t v = 0; v < rotations.size(); ++v) {
    if (anchors.unknown[v] < 0) {
      continue;
    }
    if constexpr (D == 2) {
      // Projecting [c -s; s c] onto SO(2) is normalising (c, s).
      rotations[v] = Pose2(0.0, 0.0, std::atan2(y[v].y(), y[v].x())).rotationMatrix();
    } else {
      rotations[v] = projectToSO3(y[v].transpose());
    }
  }
  return Status::Ok();
}

// Step 2 (translations, rotations fixed): t_j = t_i + R_i t_ij weighted by W = Q Omega_tt Q^T.
template <int D>
Status solveTranslations(const PoseGraph& graph, const Topology& topo, const std::vector<char>& use,
                         const std::vector<MatD<D>>& rotations, NormalEquations<D>& system,
                         std::vector<VecD<D>>& translations) {
  const std::size_t m = graph.edges.size();
  std::vector<LinearEdge<D, 1>> edges(m);
  for (std::size_t e = 0; e < m; ++e) {
    if (!use[e]) {
      continue;
    }
    const PoseGraphEdge& edge = graph.edges[e];
    const MatD<D>& ri = rotations[static_cast<std::size_t>(topo.edge_from[e])];
    const MatD<D> q = ri * measured<D>(edge).rotationMatrix();
    const MatD<D> omega_tt = edge.information.topLeftCorner<D, D>();
    edges[e].m.setIdentity();
    edges[e].w = q * omega_tt * q.transpose();
    edges[e].c = ri * measured<D>(edge).translation();
  }
  return system.template solve<1>(edges, "translation", translations);
}

template <int D>
Result<Values> chordal(const PoseGraph& graph, const Topology& topo, const Anchors& anchors) {
  using PoseT = std::conditional_t<D == 2, Pose2, Pose3>;
  const auto n = static_cast<std::size_t>(topo.size());
  std::vector<MatD<D>> rotations(n, MatD<D>::Identity());
  std::vector<VecD<D>> translations(n, VecD<D>::Zero());
  std::vector<PoseT> anchor_pose(n);
  for (std::size_t v = 0; v < n; ++v) {
    if (anchors.unknown[v] >= 0) {
      continue;
    }
    anchor_pose[v] = identityOr(graph.initial, X(topo.ids[v]), static_cast<PoseT*>(nullptr));
    rotations[v] = anchor_pose[v].rotationMatrix();
    translations[v] = anchor_pose[v].translation();
  }
  // A self-loop says nothing about relative poses; it is left out of both solves.
  std::vector<char> use(graph.edges.size());
  for (std::size_t e = 0; e < use.size(); ++e) {
    use[e] = graph.edges[e].from != graph.edges[e].to;
  }
  // The 2D rotation unknowns are 2-vectors and the 3D ones 3-row blocks, the same block
  // sizes as the translations, so one NormalEquations serves both steps.
  NormalEquations<D> system(topo, anchors, use);
  if (Status s = solveRotations<D>(graph, anchors, use, system, rotations); !s.ok()) {
    return s;
  }
  if (Status s = solveTranslations<D>(graph, topo, use, rotations, system, translations); !s.ok()) {
    return s;
  }
  Values out = graph.initial;
  for (std::size_t v = 0; v < n; ++v) {
    PoseT p = anchor_pose[v];  // anchors exactly as given
    if (anchors.unknown[v] >= 0) {
      if constexpr (D == 2) {
        p = Pose2(translations[v], std::atan2(rotations[v](1, 0), rotations[v](0, 0)));
      } else {
        p = Pose3(Eigen::Matrix3d(rotations[v]), Eigen::Vector3d(translations[v]));
      }
    }
    if constexpr (D == 2) {
      out.insertPose2(X(topo.ids[v]), p);
    } else {
      out.insertPose3(X(topo.ids[v]), p);
    }
  }
  return out;
}

}  // namespace

std::vector<std::uint64_t> PoseGraph::vertexIds() const {
  std::vector<std::uint64_t> ids;
  ids.reserve(initial.size() + 2 * edges.size());
  for (const auto& [key, v] : initial) {
    if (key.chr() == 'x') {
      ids.push_back(key.index());
    }
  }
  for (const PoseGraphEdge& e : edges) {
    ids.push_back(e.from);
    ids.push_back(e.to);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

Result<std::vector<FactorPtr>> PoseGraph::toFactors(const RobustKernel& kernel) const {
  if (Status s = checkGraph(*this); !s.ok()) {
    return s;
  }
  std::vector<FactorPtr> factors;
  factors.reserve(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const PoseGraphEdge& e = edges[i];
    Result<NoiseModel> noise = NoiseModel::fromInformation(e.information);
    if (!noise.ok()) {
      return Status::Error(edgeName(i, e) + ": " + noise.error());
    }
    if (dimension == 2) {
      factors.push_back(
          std::make_shared<BetweenPose2Factor>(X(e.from), X(e.to), e.z2, *noise, kernel));
    } else {
      factors.push_back(
          std::make_shared<BetweenPose3Factor>(X(e.from), X(e.to), e.z3, *noise, kernel));
    }
  }
  return factors;
}

// e^T Omega e with Omega exactly as stored, as g2o computes it; this stays defined for an
// Omega no noise model accepts (a hand-built graph). The error e comes from the factor itself
// (with unit noise its whitened residual is the raw error), so chi2 measures exactly what the
// optimiser minimises.
double PoseGraph::chi2(const Values& values) const {
  const Status valid = checkGraph(*this);
  OMNIMAPPER_CHECK(valid.ok(), "PoseGraph::chi2: {}", valid.message());
  const NoiseModel unit = NoiseModel::unit(informationSize(dimension));
  double sum = 0.0;
  for (const PoseGraphEdge& e : edges) {
    Eigen::VectorXd r;
    if (dimension == 2) {
      r = BetweenPose2Factor(X(e.from), X(e.to), e.z2, unit).whitenedResidual(values);
    } else {
      r = BetweenPose3Factor(X(e.from), X(e.to), e.z3, unit).whitenedResidual(values);
    }
    sum += r.dot(e.information * r);
  }
  return sum;
}

namespace {

// The breadth-first spanning tree of initializeSpanningTree: vertices in visiting order, each
// with the edge that reached it (-1 for the root); `done` marks the reached vertices.
struct SpanningTree {
  std::vector<int> order;
  std::vector<int> parent_edge;
  std::vector<char> done;
};

// A 0-1 breadth-first search: odometry edges (to == from + 1) cost 0 and all others 1, so
// each vertex is reached through the fewest non-odometry edges, ties broken by file order.
// On a chain with loop closures this composes the odometry in order (dead reckoning, as a
// g2o file's own guess usually is) and uses a loop closure only to reach a vertex the chain
// does not.
SpanningTree fewestLoopEdgesTree(const PoseGraph& graph, const Topology& topo) {
  const auto n = static_cast<std::size_t>(topo.size());
  SpanningTree tree{{}, std::vector<int>(n, -1), std::vector<char>(n, 0)};
  std::vector<int> dist(n, std::numeric_limits<int>::max());
  tree.order.reserve(n);
  std::deque<int> queue;
  dist[0] = 0;
  queue.push_back(0);
  while (!queue.empty()) {
    const int u = queue.front();
    queue.pop_front();
    if (tree.done[static_cast<std::size_t>(u)]) {
      continue;
    }
    tree.done[static_cast<std::size_t>(u)] = 1;
    tree.order.push_back(u);
    for (int k = topo.offsets[static_cast<std::size_t>(u)];
         k < topo.offsets[static_cast<std::size_t>(u) + 1]; ++k) {
      const int e = topo.incident[static_cast<std::size_t>(k)];
      const int v = topo.other(e, u);
      if (tree.done[static_cast<std::size_t>(v)]) {
        continue;
      }
      const PoseGraphEdge& edge = graph.edges[static_cast<std::size_t>(e)];
      const int w = edge.to == edge.from + 1 ? 0 : 1;
      if (dist[static_cast<std::size_t>(u)] + w < dist[static_cast<std::size_t>(v)]) {
        dist[static_cast<std::size_t>(v)] = dist[static_cast<std::size_t>(u)] + w;
        tree.parent_edge[static_cast<std::size_t>(v)] = e;
        if (w == 0) {
          queue.push_front(v);
        } else {
          queue.push_back(v);
        }
      }
    }
  }
  return tree;
}

// Composes the edge measurements down the tree. The root keeps its guess when it has one
// (even with overwrite), so the result stays in the frame of the file; a parent is always
// finished before its children in `tree.order`.
Values composeAlongTree(const PoseGraph& graph, const Topology& topo, const SpanningTree& tree,
                        bool overwrite) {
  Values out = graph.initial;
  for (int u : tree.order) {
    const Key key = X(topo.ids[static_cast<std::size_t>(u)]);
    const int e = tree.parent_edge[static_cast<std::size_t>(u)];
    if (e < 0) {
      if (!out.contains(key)) {
        if (graph.dimension == 2) {
          out.insertPose2(key, Pose2());
        } else {
          out.insertPose3(key, Pose3());
        }
      }
      continue;
    }
    if (!overwrite && graph.initial.contains(key)) {
      continue;
    }
    const PoseGraphEdge& edge = graph.edges[static_cast<std::size_t>(e)];
    const bool forward = topo.edge_to[static_cast<std::size_t>(e)] == u;
    const Key parent = X(forward ? edge.from : edge.to);
    if (graph.dimension == 2) {
      out.insertPose2(
          key, forward ? out.pose2(parent) * edge.z2 : out.pose2(parent) * edge.z2.inverse());
    } else {
      out.insertPose3(
          key, forward ? out.pose3(parent) * edge.z3 : out.pose3(parent) * edge.z3.inverse());
    }
  }
  return out;
}

}  // namespace

Result<Values> initializeSpanningTree(const PoseGraph& graph, bool overwrite) {
  if (Status s = checkGraph(graph); !s.ok()) {
    return s;
  }
  const Topology topo(graph);
  if (topo.size() == 0) {
    return graph.initial;
  }
  const SpanningTree tree = fewestLoopEdgesTree(graph, topo);
  if (tree.order.size() < tree.done.size()) {
    return unreachableError(topo, tree.done, "vertex " + std::to_string(topo.ids.front()));
  }
  return composeAlongTree(graph, topo, tree, overwrite);
}

Result<Values> initializeChordal(const PoseGraph& graph) {
  if (Status s = checkGraph(graph); !s.ok()) {
    return s;
  }
  const Topology topo(graph);
  if (topo.size() == 0) {
    return graph.initial;
  }
  Result<Anchors> anchors = chooseAnchors(graph, topo);
  if (!anchors.ok()) {
    return anchors.status();
  }
  if (graph.dimension == 2) {
    return chordal<2>(graph, topo, *anchors);
  }
  return chordal<3>(graph, topo, *anchors);
}

}  // namespace omnimapper::core
