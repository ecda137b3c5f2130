// Unit tests of core::PoseGraph (vertexIds, toFactors, chi2) and its initialisations
// (spanning tree, chordal relaxation) on synthetic graphs with known ground truth, generated
// here with fixed seeds. They live beside the graph-file tests because they exercise the same
// struct the reader fills.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <type_traits>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"

namespace omnimapper::core {
namespace {

// A 2D edge from -> to measuring z with unit information.
PoseGraphEdge edge2(std::uint64_t from, std::uint64_t to, const Pose2& z = Pose2()) {
  PoseGraphEdge e;
  e.from = from;
  e.to = to;
  e.z2 = z;
  e.information = Eigen::MatrixXd::Identity(3, 3);
  return e;
}

// The root X(0) at identity, then T_{i+1} = T_i z_{i,i+1} along the odometry
// edges (i -> i + 1) in the order `g` lists them.
template <typename Pose>
Values composedOdometry(const PoseGraph& g) {
  constexpr bool k2d = std::is_same_v<Pose, Pose2>;
  Values out;
  const auto insert = [&out](Key key, const Pose& pose) {
    if constexpr (k2d) {
      out.insertPose2(key, pose);
    } else {
      out.insertPose3(key, pose);
    }
  };
  Pose t;
  insert(X(0), t);
  for (const auto& e : g.edges) {
    if (e.to != e.from + 1) continue;
    if constexpr (k2d) {
      t = t * e.z2;
    } else {
      t = t * e.z3;
    }
    insert(X(e.to), t);
  }
  return out;
}

Eigen::MatrixXd randomSpd(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a.data()[i] = u(rng);
  }
  return 10.0 * (a * a.transpose() + 0.2 * Eigen::MatrixXd::Identity(n, n));
}

Eigen::Vector3d randomVector(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}

struct Synthetic {
  PoseGraph graph;
  Values truth;
};

// A robot driving `laps` laps of a circle (2D) or of stacked rings (3D), `per_lap` poses per
// lap, with odometry i -> i+1 and loop closures i -> i + per_lap (the same place one lap
// later), plus a few random closures between nearby poses. Noise-free when the sigmas are 0;
// the information is then a random SPD matrix (so anisotropy and cross terms are exercised),
// else diag(1 / sigma^2).
Synthetic makeGraph(int dimension, int laps, int per_lap, double sigma_t, double sigma_r,
                    std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Synthetic s;
  s.graph.dimension = dimension;
  const int n = laps * per_lap;
  std::vector<Pose2> p2(static_cast<std::size_t>(n));
  std::vector<Pose3> p3(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / per_lap;
    const int lap = i / per_lap;
    const double r = 10.0 + 0.5 * std::sin(3.0 * a) + 0.3 * lap;
    if (dimension == 2) {
      p2[i] =
          Pose2(r * std::cos(a) + 2.0, r * std::sin(a) - 1.0, a + M_PI / 2 + 0.1 * std::sin(5 * a));
      s.truth.insertPose2(X(i), p2[i]);
    } else {
      const Eigen::Quaterniond q =
          Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())) *
          expQuaternion(randomVector(rng, 0.3));
      p3[i] = Pose3(q, Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 1.5 * i / per_lap));
      s.truth.insertPose3(X(i), p3[i]);
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i + 1 < n; ++i) {
    pairs.emplace_back(i, i + 1);
  }
  for (int i = 0; i + per_lap < n; ++i) {
    pairs.emplace_back(i, i + per_lap);
  }
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int k = 0; k < n / 10; ++k) {
    const int i = pick(rng);
    const int j = std::min(n - 1, i + 2 + k % 5);
    if (j != i) {
      pairs.emplace_back(j, i);  // some edges point backwards
    }
  }
  std::normal_distribution<double> nt(0.0, 1.0);
  for (auto [i, j] : pairs) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint64_t>(i);
    e.to = static_cast<std::uint64_t>(j);
    const bool noisy = sigma_t > 0.0;
    if (dimension == 2) {
      const Pose2 z = p2[i].between(p2[j]);
      e.z2 = noisy ? Pose2(z.x() + sigma_t * nt(rng), z.y() + sigma_t * nt(rng),
                           z.theta() + sigma_r * nt(rng))
                   : z;
      e.information =
          noisy ? Eigen::MatrixXd(Eigen::Vector3d(1 / (sigma_t * sigma_t), 1 / (sigma_t * sigma_t),
                                                  1 / (sigma_r * sigma_r))
                                      .asDiagonal())
                : randomSpd(3, rng);
    } else {
      const Pose3 z = p3[i].between(p3[j]);
      e.z3 = noisy ? Pose3(z.rotation() * expQuaternion(randomVector(rng, sigma_r)),
                           z.translation() + randomVector(rng, sigma_t))
                   : z;
      Eigen::VectorXd d(6);
      // g2o's rotation error is the quaternion vector part, about half the angle.
      d << Eigen::Vector3d::Constant(1 / (sigma_t * sigma_t)),
          Eigen::Vector3d::Constant(4 / (sigma_r * sigma_r));
      e.information = noisy ? Eigen::MatrixXd(d.asDiagonal()) : randomSpd(6, rng);
    }
    s.graph.edges.push_back(e);
  }
  // Only the anchor has a guess: the initialisations must produce the rest.
  s.graph.initial.insert(X(0), s.truth.at(X(0)));
  return s;
}

void expectPosesNear(const PoseGraph& graph, const Values& a, const Values& b, double tol) {
  for (std::uint64_t id : graph.vertexIds()) {
    ASSERT_TRUE(a.contains(X(id))) << id;
    ASSERT_TRUE(b.contains(X(id))) << id;
    if (graph.dimension == 2) {
      EXPECT_TRUE(a.pose2(X(id)).isApprox(b.pose2(X(id)), tol))
          << id << ": " << a.pose2(X(id)).toString() << " vs " << b.pose2(X(id)).toString();
    } else {
      EXPECT_TRUE(a.pose3(X(id)).isApprox(b.pose3(X(id)), tol))
          << id << ": " << a.pose3(X(id)).toString() << " vs " << b.pose3(X(id)).toString();
    }
  }
}

// ---- PoseGraph basics -----------------------------------------------------------------------

TEST(PoseGraph, VertexIdsAreTheSortedUnion) {
  PoseGraph g;
  g.initial.insertPose2(X(7), Pose2());
  g.initial.insert(L(1), Variable::fromPoint2(Eigen::Vector2d::Zero()));  // not a vertex
  g.edges = {edge2(9, 2), edge2(2, 7)};
  EXPECT_EQ(g.vertexIds(), (std::vector<std::uint64_t>{2, 7, 9}));
}

TEST(PoseGraph, Chi2OfOneEdgeIsTheG2oValue) {
  // T0 = I, T1 = (1, 0, 0), z = (0.9, 0, 0.1): E = z^-1 T1 = (R(-0.1) (0.1, 0), -0.1).
  PoseGraph g;
  PoseGraphEdge e;
  e.from = 0;
  e.to = 1;
  e.z2 = Pose2(0.9, 0.0, 0.1);
  Eigen::Matrix3d info;
  info << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 100;
  e.information = info;
  g.edges.push_back(e);
  Values v;
  v.insertPose2(X(0), Pose2());
  v.insertPose2(X(1), Pose2(1.0, 0.0, 0.0));
  const Eigen::Vector3d err(0.1 * std::cos(0.1), -0.1 * std::sin(0.1), -0.1);
  EXPECT_NEAR(g.chi2(v), err.dot(info * err), 1e-14);

  auto factors = g.toFactors();
  ASSERT_TRUE(factors.ok()) << factors.error();
  ASSERT_EQ(factors->size(), 1u);
  EXPECT_EQ((*factors)[0]->typeName(), "BetweenPose2");
  EXPECT_EQ((*factors)[0]->keys(), (std::vector<Key>{X(0), X(1)}));
  EXPECT_NEAR((*factors)[0]->chi2(v), g.chi2(v), 1e-12);
}

TEST(PoseGraph, Chi2MatchesFactorsIn3DAndIsZeroAtTruth) {
  const Synthetic s = makeGraph(3, 2, 20, 0.0, 0.0, 1);
  EXPECT_LT(s.graph.chi2(s.truth), 1e-20);
  const Synthetic noisy = makeGraph(3, 2, 20, 0.05, 0.05, 2);
  auto factors = noisy.graph.toFactors(*RobustKernel::create(RobustKernel::Type::kHuber, 2.0));
  ASSERT_TRUE(factors.ok()) << factors.error();
  ASSERT_EQ(factors->size(), noisy.graph.edges.size());
  EXPECT_EQ(factors->front()->typeName(), "BetweenPose3");
  EXPECT_EQ(factors->front()->robustKernel().type(), RobustKernel::Type::kHuber);
  double sum = 0.0;
  for (const auto& f : *factors) {
    sum += f->chi2(noisy.truth);
  }
  EXPECT_GT(sum, 1.0);
  EXPECT_NEAR(noisy.graph.chi2(noisy.truth), sum, 1e-9 * sum);
}

TEST(PoseGraph, ToFactorsNamesTheBadEdge) {
  PoseGraph g;
  g.edges = {edge2(3, 4), edge2(3, 4)};
  g.edges[1].information(1, 1) = -1.0;
  auto r = g.toFactors();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("edge 1 (3 -> 4)"), std::string::npos) << r.error();
  g.edges[1].information = Eigen::MatrixXd::Identity(6, 6);
  auto sized = g.toFactors();
  ASSERT_FALSE(sized.ok());
  EXPECT_NE(sized.error().find("6x6, expected 3x3"), std::string::npos) << sized.error();
}

// ---- spanning tree --------------------------------------------------------------------------

TEST(SpanningTree, EdgesOnlyChainComposesTheOdometryInOrder) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    Synthetic s = makeGraph(dim, 3, 30, 0.05, 0.05, 3);
    s.graph.initial = Values();
    // A loop closure listed before the odometry must not be preferred.
    PoseGraphEdge first = s.graph.edges[40];
    first.from = 0;
    first.to = 10;
    s.graph.edges.insert(s.graph.edges.begin(), first);
    auto init = initializeSpanningTree(s.graph, false);
    ASSERT_TRUE(init.ok()) << init.error();
    const int n = 90;
    ASSERT_EQ(init->size(), static_cast<std::size_t>(n));
    // Expected: the root at identity, then T_{i+1} = T_i z_{i,i+1}.
    const Values expected =
        dim == 2 ? composedOdometry<Pose2>(s.graph) : composedOdometry<Pose3>(s.graph);
    expectPosesNear(s.graph, *init, expected, 1e-12);
  }
}

TEST(SpanningTree, ReversedEdgesAndBranches) {
  // 0 <- 1 <- 2 stored backwards, and vertex 50 only reachable through a closure from 1.
  PoseGraph g;
  const Pose2 a(1.0, 0.5, 0.3), b(0.5, -1.0, -0.2), c(2.0, 0.0, 1.0);
  g.edges = {edge2(1, 0, a.inverse()), edge2(2, 1, b.inverse()), edge2(1, 50, c)};
  g.initial.insertPose2(X(0), Pose2(5.0, 5.0, 0.5));
  auto init = initializeSpanningTree(g, true);
  ASSERT_TRUE(init.ok()) << init.error();
  const Pose2 t0(5.0, 5.0, 0.5);
  EXPECT_TRUE(init->pose2(X(0)).isApprox(t0, 0.0));  // the root keeps its guess
  EXPECT_TRUE(init->pose2(X(1)).isApprox(t0 * a, 1e-12));
  EXPECT_TRUE(init->pose2(X(2)).isApprox(t0 * a * b, 1e-12));
  EXPECT_TRUE(init->pose2(X(50)).isApprox(t0 * a * c, 1e-12));
}

TEST(SpanningTree, OverwriteControlsExistingGuesses) {
  Synthetic s = makeGraph(2, 1, 10, 0.0, 0.0, 4);
  const Pose2 guess(100.0, 0.0, 0.0);
  s.graph.initial.insertPose2(X(4), guess);
  auto kept = initializeSpanningTree(s.graph, false);
  ASSERT_TRUE(kept.ok()) << kept.error();
  EXPECT_TRUE(kept->pose2(X(4)).isApprox(guess, 0.0));
  // x5 is composed from x4's value in the result.
  EXPECT_TRUE(
      kept->pose2(X(5)).isApprox(guess * s.truth.pose2(X(4)).between(s.truth.pose2(X(5))), 1e-9));
  auto replaced = initializeSpanningTree(s.graph, true);
  ASSERT_TRUE(replaced.ok()) << replaced.error();
  expectPosesNear(s.graph, *replaced, s.truth, 1e-9);
}

TEST(SpanningTree, UnreachableVertexIsAnError) {
  PoseGraph g;
  g.edges = {edge2(0, 1), edge2(10, 11)};
  auto r = initializeSpanningTree(g, false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("vertex 10 is not connected to vertex 0 (2 unreachable vertices: "
                           "10, 11)"),
            std::string::npos)
      << r.error();
  auto c = initializeChordal(g);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("vertex 10 is not connected to vertex 0"), std::string::npos)
      << c.error();
}

// ---- chordal relaxation ---------------------------------------------------------------------

TEST(Chordal, NoiseFreeGraphsAreRecoveredExactly) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    const Synthetic s = makeGraph(dim, 3, 40, 0.0, 0.0, 10 + dim);
    auto init = initializeChordal(s.graph);
    ASSERT_TRUE(init.ok()) << init.error();
    ASSERT_EQ(init->size(), s.truth.size());
    expectPosesNear(s.graph, *init, s.truth, 1e-6);
    EXPECT_LT(s.graph.chi2(*init), 1e-9);
  }
}

TEST(Chordal, FixedVerticesAreTheAnchors) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    Synthetic s = makeGraph(dim, 2, 30, 0.0, 0.0, 20 + dim);
    s.graph.initial = Values();
    s.graph.fixed = {7, 33};
    s.graph.initial.insert(X(7), s.truth.at(X(7)));
    s.graph.initial.insert(X(33), s.truth.at(X(33)));
    auto init = initializeChordal(s.graph);
    ASSERT_TRUE(init.ok()) << init.error();
    expectPosesNear(s.graph, *init, s.truth, 1e-6);
    EXPECT_EQ(init->at(X(7)).value(), s.truth.at(X(7)).value());  // exactly as given
  }
}

TEST(Chordal, NoisyGraphsAreNoWorseThanTheSpanningTree) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    const Synthetic s = makeGraph(dim, 4, 60, 0.05, 0.05, 30 + dim);
    auto chordal = initializeChordal(s.graph);
    auto tree = initializeSpanningTree(s.graph, true);
    ASSERT_TRUE(chordal.ok()) << chordal.error();
    ASSERT_TRUE(tree.ok()) << tree.error();
    const double c = s.graph.chi2(*chordal);
    const double t = s.graph.chi2(*tree);
    const double truth = s.graph.chi2(s.truth);
    RecordProperty("chi2_chordal", std::to_string(c));
    RecordProperty("chi2_tree", std::to_string(t));
    EXPECT_LE(c, t);
    // Not just better than a poor tree: within a small factor of the truth's chi2.
    EXPECT_LT(c, 20.0 * truth) << "chordal " << c << ", tree " << t << ", truth " << truth;
  }
}

TEST(Chordal, EmptyGraphAndSelfLoops) {
  PoseGraph empty;
  auto r = initializeChordal(empty);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->empty());

  Synthetic s = makeGraph(2, 1, 10, 0.0, 0.0, 40);
  PoseGraphEdge loop = s.graph.edges[0];
  loop.to = loop.from;
  s.graph.edges.push_back(loop);
  auto init = initializeChordal(s.graph);
  ASSERT_TRUE(init.ok()) << init.error();
  expectPosesNear(s.graph, *init, s.truth, 1e-6);
}

TEST(Chordal, RejectsIndefiniteRotationInformation) {
  Synthetic s = makeGraph(3, 1, 10, 0.0, 0.0, 41);
  s.graph.edges[3].information(4, 4) = -50.0;
  auto r = initializeChordal(s.graph);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("edge 3 (3 -> 4)"), std::string::npos) << r.error();
}

// The graph the reader produces feeds the initialisers directly (an edges-only g2o file).
TEST(Chordal, FromAnEdgesOnlyFile) {
  const Synthetic s = makeGraph(2, 2, 25, 0.0, 0.0, 42);
  PoseGraph edges_only = s.graph;
  edges_only.initial = Values();
  auto parsed = io::parseGraph(io::formatG2o(edges_only), "edges.g2o");
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  auto init = initializeChordal(*parsed);
  ASSERT_TRUE(init.ok()) << init.error();
  // Anchored at identity instead of the truth's first pose: compare relative poses.
  const Pose2 offset = s.truth.pose2(X(0));
  for (std::uint64_t id : parsed->vertexIds()) {
    EXPECT_TRUE((offset * init->pose2(X(id))).isApprox(s.truth.pose2(X(id)), 1e-6)) << id;
  }
}

}  // namespace
}  // namespace omnimapper::core
