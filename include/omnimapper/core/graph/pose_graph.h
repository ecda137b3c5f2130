// PoseGraph: a plain pose graph as stored in g2o/TORO files (vertices with
// optional initial guesses, relative-pose edges with full information
// matrices, fixed vertices), and the initialisations an optimiser needs when
// the file's guess is missing or poor.
//
// Vertex id n is the key X(n). Edges keep the information matrix exactly as
// read, so a write -> read round trip is bit-exact.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <set>
#include <vector>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/values.h"

namespace omnimapper::core {

struct PoseGraphEdge {
  std::uint64_t from = 0;
  std::uint64_t to = 0;
  Pose2 z2;                     ///< used when the graph is 2D
  Pose3 z3;                     ///< used when the graph is 3D
  Eigen::MatrixXd information;  ///< 3x3 (x, y, theta) or 6x6 (x, y, z, qx, qy, qz)
};

struct PoseGraph {
  int dimension = 2;  ///< 2 (SE(2)) or 3 (SE(3))
  /// Initial guesses; may be empty or partial (edges-only files).
  Values initial;
  std::vector<PoseGraphEdge> edges;
  std::set<std::uint64_t> fixed;  ///< vertex ids held constant (g2o FIX)
  /// Edges whose information matrix was not positive definite and was
  /// repaired (eigenvalues clamped) at load time; indices into `edges`.
  std::vector<std::size_t> repaired_edges;
  /// Records skipped at load time because their tag carries no pose-graph
  /// information (io::readGraphFile's allow-list, e.g. g2o ROBOTLASER1 sensor
  /// data). Blank and '#' comment lines are not counted.
  std::size_t skipped_lines = 0;

  /// All vertex ids that appear in vertices or edges, sorted.
  std::vector<std::uint64_t> vertexIds() const;
  /// One BetweenPose2Factor/BetweenPose3Factor per edge, in edge order.
  Result<std::vector<FactorPtr>> toFactors(const RobustKernel& kernel = RobustKernel()) const;
  /// Sum of g2o chi2 over the edges at `values` (every vertex must be present).
  double chi2(const Values& values) const;
};

/// Initial guess by composing edges along a breadth-first spanning tree from
/// the smallest vertex id (odometry edges i -> i+1 are preferred, so a plain
/// chain is composed in order). Vertices already in `graph.initial` are
/// replaced only when `overwrite` is true. Unreachable vertices are an error.
Result<Values> initializeSpanningTree(const PoseGraph& graph, bool overwrite);

/// Rotation initialisation by chordal relaxation (Carlone et al., "Initialization
/// techniques for 3D SLAM: a survey on rotation estimation and its use in pose graph
/// optimization", ICRA 2015, section III-B): solve for unconstrained rotation matrices
/// minimising sum ||R_j - R_i Z_ij||_F^2 (weighted) with the first vertex anchored,
/// project each onto SO(2)/SO(3), then solve the translations by linear least
/// squares with rotations fixed. Returns a complete Values.
Result<Values> initializeChordal(const PoseGraph& graph);

}  // namespace omnimapper::core
