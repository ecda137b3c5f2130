// `omnimapper generate-graph`: a noisy synthetic 2D pose graph with loop
// closures (a Manhattan-world random walk, in the style of Olson's M3500), so
// the default demo needs no downloaded data. Ground truth is written beside it.
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"

namespace omnimapper::apps {

namespace {

struct GenerateArgs {
  std::string output;
  int poses = 2000;
  unsigned seed = 42;
  double sigma_xy = 0.05;     // metres per step
  double sigma_theta = 0.01;  // radians per step
  double loop_radius = 1.5;   // metres
  int min_loop_gap = 30;      // steps
};

int runGenerate(const GenerateArgs& a) {
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> nxy(0.0, a.sigma_xy), nth(0.0, a.sigma_theta);
  std::uniform_real_distribution<double> uni(0.0, 1.0);

  // Ground truth: unit steps on a grid of 10 x 10 cells, turning at random at
  // intersections and turning back at the borders, so the walk revisits places.
  std::vector<core::Pose2> truth;
  truth.emplace_back(0.0, 0.0, 0.0);
  for (int i = 1; i < a.poses; ++i) {
    core::Pose2 p = truth.back();
    double turn = 0.0;
    const double u = uni(rng);
    if (u < 0.15) turn = M_PI / 2;
    else if (u < 0.30) turn = -M_PI / 2;
    const core::Pose2 ahead = p * core::Pose2(1.0, 0.0, turn);
    if (std::abs(ahead.x()) > 10.0 || std::abs(ahead.y()) > 10.0) turn = M_PI;
    truth.push_back(p * core::Pose2(1.0, 0.0, 0.0) * core::Pose2(0.0, 0.0, turn));
  }

  core::PoseGraph graph;
  graph.dimension = 2;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = 1.0 / (a.sigma_xy * a.sigma_xy);
  info(2, 2) = 1.0 / (a.sigma_theta * a.sigma_theta);
  auto noisy = [&](const core::Pose2& z) { return z * core::Pose2(nxy(rng), nxy(rng), nth(rng)); };
  core::Pose2 odom_pose = truth[0];
  graph.initial.insertPose2(core::X(0), odom_pose);
  for (int i = 1; i < a.poses; ++i) {
    core::PoseGraphEdge e;
    e.from = static_cast<std::uint64_t>(i - 1);
    e.to = static_cast<std::uint64_t>(i);
    e.z2 = noisy(truth[i - 1].between(truth[i]));
    e.information = info;
    graph.edges.push_back(e);
    odom_pose = odom_pose * e.z2;
    graph.initial.insertPose2(core::X(static_cast<std::uint64_t>(i)), odom_pose);
    // One loop closure per revisit: to the nearest earlier pose within the
    // radius and past the gap (as a place recogniser would report it).
    int best = -1;
    double best_d = a.loop_radius;
    for (int j = 0; j + a.min_loop_gap < i; ++j) {
      const double d = (truth[j].translation() - truth[i].translation()).norm();
      if (d <= best_d) {
        best_d = d;
        best = j;
      }
    }
    if (best >= 0) {
      const int j = best;
      core::PoseGraphEdge l;
      l.from = static_cast<std::uint64_t>(j);
      l.to = static_cast<std::uint64_t>(i);
      l.z2 = noisy(truth[j].between(truth[i]));
      l.information = info;
      graph.edges.push_back(l);
    }
  }
  auto status = io::writeG2o(a.output, graph);
  if (!status.ok()) throw std::runtime_error(status.message());
  core::PoseGraph gt;
  gt.dimension = 2;
  for (int i = 0; i < a.poses; ++i) gt.initial.insertPose2(core::X(static_cast<std::uint64_t>(i)), truth[i]);
  const std::string gt_path = a.output + ".groundtruth.g2o";
  status = io::writeG2o(gt_path, gt);
  if (!status.ok()) throw std::runtime_error(status.message());
  std::cout << "wrote " << a.output << " (" << a.poses << " poses, " << graph.edges.size()
            << " edges, " << graph.edges.size() - static_cast<std::size_t>(a.poses - 1)
            << " loop closures, seed " << a.seed << ") and ground truth " << gt_path << "\n";
  return 0;
}

}  // namespace

void registerGenerateGraphCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand("generate-graph", "Write a noisy synthetic 2D pose graph with loop closures");
  cmd->add_option("-o,--output", args->output, "output g2o file")->required();
  cmd->add_option("--poses", args->poses, "number of poses")->check(CLI::Range(2, 10000000));
  cmd->add_option("--seed", args->seed, "random seed");
  cmd->add_option("--sigma-xy", args->sigma_xy, "odometry noise per step, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--sigma-theta", args->sigma_theta, "odometry noise per step, radians")->check(CLI::PositiveNumber);
  cmd->add_option("--loop-radius", args->loop_radius, "loop closure radius, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--min-loop-gap", args->min_loop_gap, "minimum steps between loop ends")->check(CLI::Range(1, 1000000));
  cmd->callback([args, exit_code]() {
    try {
      *exit_code = runGenerate(*args);
    } catch (const std::exception& e) {
      std::cerr << "omnimapper generate-graph: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace omnimapper::apps
