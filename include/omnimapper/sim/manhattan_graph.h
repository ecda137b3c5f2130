// generateManhattanGraph: a noisy synthetic 2D pose graph with loop closures,
// a Manhattan-world random walk in the style of Olson's M3500, so demos and
// benchmarks need no downloaded data (`omnimapper generate-graph`).
//
// Ground truth: unit steps (1 m) on a grid, turning +-90 degrees at random
// (15 % each) at every intersection and turning back at the border of the
// square [-10, 10]^2 m, so the walk revisits places.
// Measurements: odometry i-1 -> i and one loop closure per revisit, to the
// nearest earlier pose within loop_radius that is more than min_loop_gap
// steps back (as a place recogniser would report it). Each is the true
// relative pose times a noise pose (N(0, sigma_xy^2) per axis, N(0,
// sigma_theta^2) in heading); the information is diag(1/sigma^2).
// The initial guess composes the noisy odometry from the true first pose.
//
// Determinism: one std::mt19937_64 seeded with `seed`; the same options give
// the same graph, bit for bit, with the same standard library.
#pragma once

#include <cstddef>
#include <cstdint>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/pose_graph.h"

namespace omnimapper::sim {

struct ManhattanGraphOptions {
  /// Most poses generate-graph accepts. The loop-closure search compares each
  /// pose with every earlier one (quadratic: 100k poses take ~20 s and 180 MB;
  /// 1M took 9 min and 1.1 GB), so the advertised maximum is 100k.
  static constexpr int kMaxPoses = 100'000;
  int poses = 2000;          ///< vertices, in [2, kMaxPoses]
  std::uint64_t seed = 42;   ///< random seed of the walk and the noise
  double sigma_xy = 0.05;    ///< odometry and loop noise per axis, metres, > 0
  double sigma_theta = 0.01; ///< heading noise, radians, > 0
  double loop_radius = 1.5;  ///< loop-closure search radius, metres, > 0
  int min_loop_gap = 30;     ///< steps between the two ends of a loop, >= 1
  /// OK, or which option is out of range.
  core::Status validate() const;
};

struct ManhattanGraph {
  /// 2D graph: X(0) .. X(poses-1) with the odometry guess, the odometry edges
  /// i-1 -> i in order, each followed by the loop closure ending at i, if any.
  core::PoseGraph graph;
  core::PoseGraph ground_truth;  ///< the true poses only (no edges)
  std::size_t loop_closures = 0;
};

core::Result<ManhattanGraph> generateManhattanGraph(const ManhattanGraphOptions& options);

}  // namespace omnimapper::sim
