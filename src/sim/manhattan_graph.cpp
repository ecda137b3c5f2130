#include "omnimapper/sim/manhattan_graph.h"

#include <cmath>
#include <random>
#include <vector>

namespace omnimapper::sim {

namespace {

constexpr double kGridHalfSize = 10.0;  // metres
constexpr double kTurnProbability = 0.15;

std::vector<core::Pose2> manhattanWalk(int poses, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<core::Pose2> truth;
  truth.reserve(static_cast<std::size_t>(poses));
  truth.emplace_back(0.0, 0.0, 0.0);
  for (int i = 1; i < poses; ++i) {
    const core::Pose2 p = truth.back();
    double turn = 0.0;
    const double u = uni(rng);
    if (u < kTurnProbability) {
      turn = M_PI / 2;
    } else if (u < 2 * kTurnProbability) {
      turn = -M_PI / 2;
    }
    const core::Pose2 ahead = p * core::Pose2(1.0, 0.0, turn);
    if (std::abs(ahead.x()) > kGridHalfSize || std::abs(ahead.y()) > kGridHalfSize) turn = M_PI;
    truth.push_back(p * core::Pose2(1.0, 0.0, 0.0) * core::Pose2(0.0, 0.0, turn));
  }
  return truth;
}

// The nearest earlier pose within the radius and past the gap; -1 when none.
int loopPartner(const std::vector<core::Pose2>& truth, int i, const ManhattanGraphOptions& o) {
  int best = -1;
  double best_d = o.loop_radius;
  for (int j = 0; j + o.min_loop_gap < i; ++j) {
    const double d = (truth[j].translation() - truth[i].translation()).norm();
    if (d <= best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

}  // namespace

core::Status ManhattanGraphOptions::validate() const {
  if (poses < 2) return core::Status::Error("poses must be >= 2, got " + std::to_string(poses));
  if (poses > kMaxPoses) {
    return core::Status::Error("poses must be at most " + std::to_string(kMaxPoses) + ", got " +
                               std::to_string(poses) +
                               " (the loop-closure search compares each pose with every earlier "
                               "one: 100000 poses take about 20 s)");
  }
  if (!(sigma_xy > 0.0) || !std::isfinite(sigma_xy)) {
    return core::Status::Error("sigma_xy must be > 0 (metres)");
  }
  if (!(sigma_theta > 0.0) || !std::isfinite(sigma_theta)) {
    return core::Status::Error("sigma_theta must be > 0 (radians)");
  }
  if (!(loop_radius > 0.0) || !std::isfinite(loop_radius)) {
    return core::Status::Error("loop_radius must be > 0 (metres)");
  }
  if (min_loop_gap < 1) return core::Status::Error("min_loop_gap must be >= 1 (steps)");
  return core::Status::Ok();
}

core::Result<ManhattanGraph> generateManhattanGraph(const ManhattanGraphOptions& o) {
  if (core::Status s = o.validate(); !s) return s;
  std::mt19937_64 rng(o.seed);
  const std::vector<core::Pose2> truth = manhattanWalk(o.poses, rng);

  std::normal_distribution<double> nxy(0.0, o.sigma_xy), nth(0.0, o.sigma_theta);
  // The draws in this order (heading, y, x) reproduce the graphs written by
  // earlier versions of generate-graph, whose Pose2(nxy, nxy, nth) argument
  // list GCC evaluated right to left.
  auto noisy = [&](const core::Pose2& z) {
    const double th = nth(rng);
    const double y = nxy(rng);
    const double x = nxy(rng);
    return z * core::Pose2(x, y, th);
  };
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = 1.0 / (o.sigma_xy * o.sigma_xy);
  info(2, 2) = 1.0 / (o.sigma_theta * o.sigma_theta);

  ManhattanGraph out;
  core::PoseGraph& graph = out.graph;
  graph.dimension = 2;
  core::Pose2 odom_pose = truth[0];
  graph.initial.insertPose2(core::X(0), odom_pose);
  auto addEdge = [&](int from, int to) {
    core::PoseGraphEdge e;
    e.from = static_cast<std::uint64_t>(from);
    e.to = static_cast<std::uint64_t>(to);
    e.z2 = noisy(truth[from].between(truth[to]));
    e.information = info;
    graph.edges.push_back(e);
    return e.z2;
  };
  for (int i = 1; i < o.poses; ++i) {
    odom_pose = odom_pose * addEdge(i - 1, i);
    graph.initial.insertPose2(core::X(static_cast<std::uint64_t>(i)), odom_pose);
    if (const int j = loopPartner(truth, i, o); j >= 0) {
      addEdge(j, i);
      ++out.loop_closures;
    }
  }
  out.ground_truth.dimension = 2;
  for (int i = 0; i < o.poses; ++i) {
    out.ground_truth.initial.insertPose2(core::X(static_cast<std::uint64_t>(i)), truth[i]);
  }
  return out;
}

}  // namespace omnimapper::sim
