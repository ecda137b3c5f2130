#include "omnimapper/sim/manhattan_graph.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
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

// The nearest earlier pose within the radius and past the gap, the latest of
// equally near ones; -1 when none. The walk revisits a few hundred lattice
// points, so the poses are grouped by their exact position (every pose of a
// group is equally far from any query, and the latest eligible one wins the
// tie) and the groups by a grid of loop_radius cells: a query looks at the
// groups of 3 x 3 cells instead of at every earlier pose. The same answer as
// the scan over all poses, in O(groups nearby) instead of O(i) -- the scan
// made 100k poses take 16 s.
class LoopPartners {
 public:
  LoopPartners(const std::vector<core::Pose2>& truth, const ManhattanGraphOptions& o)
      : truth_(truth), o_(o) {}

  int partner(int i) {
    // Poses j with j + min_loop_gap < i become eligible in index order.
    for (; next_ + o_.min_loop_gap < i; ++next_) add(next_);
    const Eigen::Vector2d q = truth_[static_cast<std::size_t>(i)].translation();
    const auto [cx, cy] = cellOf(q);
    int best = -1;
    double best_d = o_.loop_radius;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto cell = cells_.find({cx + dx, cy + dy});
        if (cell == cells_.end()) continue;
        for (const std::size_t g : cell->second) {
          const Group& group = groups_[g];
          const double d = (group.position - q).norm();
          if (d < best_d || (d == best_d && group.latest > best)) {
            best_d = d;
            best = group.latest;
          }
        }
      }
    }
    return best;
  }

 private:
  struct Group {
    Eigen::Vector2d position;
    int latest;  ///< the highest eligible index at this exact position
  };
  using Cell = std::pair<std::int64_t, std::int64_t>;

  Cell cellOf(const Eigen::Vector2d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / o_.loop_radius)),
            static_cast<std::int64_t>(std::floor(p.y() / o_.loop_radius))};
  }

  void add(int j) {
    const Eigen::Vector2d p = truth_[static_cast<std::size_t>(j)].translation();
    const auto [it, inserted] = group_of_.emplace(std::make_pair(p.x(), p.y()), groups_.size());
    if (inserted) {
      groups_.push_back({p, j});
      cells_[cellOf(p)].push_back(it->second);
    } else {
      groups_[it->second].latest = j;
    }
  }

  const std::vector<core::Pose2>& truth_;
  const ManhattanGraphOptions& o_;
  int next_ = 0;
  std::vector<Group> groups_;
  std::map<std::pair<double, double>, std::size_t> group_of_;  ///< exact position -> group
  std::map<Cell, std::vector<std::size_t>> cells_;
};

}  // namespace

core::Status ManhattanGraphOptions::validate() const {
  if (poses < 2) return core::Status::Error("poses must be >= 2, got " + std::to_string(poses));
  if (poses > kMaxPoses) {
    return core::Status::Error("poses must be at most " + std::to_string(kMaxPoses) + ", got " +
                               std::to_string(poses) +
                               " (the graph is built and written in memory, about 1 KB per pose)");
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
  LoopPartners partners(truth, o);
  for (int i = 1; i < o.poses; ++i) {
    odom_pose = odom_pose * addEdge(i - 1, i);
    graph.initial.insertPose2(core::X(static_cast<std::uint64_t>(i)), odom_pose);
    if (const int j = partners.partner(i); j >= 0) {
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
