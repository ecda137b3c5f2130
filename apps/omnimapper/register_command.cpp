// `omnimapper register SOURCE TARGET [--method gicp|point_to_plane|point_to_point]
//  [--voxel M] [--init x,y,z,roll,pitch,yaw] [--json]`: one pairwise 3D
// registration with omnimapper::registration (docs/registration.md).
//
// Reads PCD, PLY (PCL) and KITTI .bin; drops NaN points (counted); voxel-
// downsamples both clouds when --voxel > 0; registers the source onto the
// target from --init (T_target_source: metres, radians, R = Rz(yaw) Ry(pitch)
// Rx(roll)). Prints transform (4x4 row-major T_target_source, p_target =
// T * p_source), fitness (inlier fraction of the source), rmse (m, inliers),
// iterations and time_ms (preparation + registration, file reading excluded);
// --json prints one JSON object with the same keys and more. Not converging
// is a result (converged: false, exit 0); unreadable or unusable input is an
// error (exit 1).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "tool_commands.h"
#include "omnimapper/eval/json_report.h"
#include "omnimapper/registration/cloud_io.h"
#include "omnimapper/registration/registration.h"
#include "omnimapper/registration/voxel_grid.h"

namespace omnimapper::apps {

namespace {

namespace reg = omnimapper::registration;

struct RegisterArgs {
  std::string source;
  std::string target;
  std::string method = "gicp";
  double voxel = 0.0;
  std::string init;
  double max_distance = 2.0;
  int max_iterations = 64;
  std::string kernel = "none";
  double kernel_scale = 1.0;
  std::size_t neighbors = 20;
  bool json = false;
};

Eigen::Isometry3d parseInit(const std::string& text) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (text.empty()) return T;
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x)) {
      throw std::runtime_error("--init: '" + item + "' is not a finite number (expected " +
                               "x,y,z,roll,pitch,yaw in metres and radians)");
    }
    v.push_back(x);
  }
  if (v.size() != 6) {
    throw std::runtime_error(
        "--init: expected 6 comma-separated numbers x,y,z,roll,pitch,yaw, got " +
        std::to_string(v.size()));
  }
  T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

// A matrix as rows of numbers. JSON has no NaN/inf: eval::dumpJsonReport
// refuses them (naming the key), so a diverged solve is an error, not null.
template <class M>
omnimapper::eval::JsonDocument rows(const M& m) {
  omnimapper::eval::JsonDocument out = omnimapper::eval::JsonDocument::array();
  for (int r = 0; r < m.rows(); ++r) {
    omnimapper::eval::JsonDocument row = omnimapper::eval::JsonDocument::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

struct Loaded {
  reg::Points points;
  std::size_t read = 0;  // finite points in the file
  std::size_t dropped_nan = 0;
};

Loaded load(const std::string& path) {
  Loaded l;
  l.points = orThrow(reg::readCloudFile(path, &l.dropped_nan));
  l.read = l.points.size();
  return l;
}

int runRegister(const RegisterArgs& a) {
  reg::RegistrationOptions o;
  o.method = orThrow(reg::parseMethod(a.method));
  o.kernel = orThrow(reg::parseKernel(a.kernel));
  o.kernel_scale = a.kernel_scale;
  o.max_correspondence_distance = a.max_distance;
  o.max_iterations = a.max_iterations;
  if (core::Status s = o.validate(); !s) throw std::runtime_error(s.message());
  const Eigen::Isometry3d init = parseInit(a.init);

  Loaded source = load(a.source);
  Loaded target = load(a.target);
  for (const Loaded* l : {&source, &target}) {
    if (l->dropped_nan > 0) {
      std::cerr << "omnimapper register: " << (l == &source ? a.source : a.target) << ": dropped "
                << l->dropped_nan << " NaN/inf points\n";
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  reg::PrepareOptions po = reg::PrepareOptions::forMethod(o.method);
  po.num_neighbors = a.neighbors;
  reg::Points src = reg::voxelDownsample(source.points, a.voxel);
  reg::Points tgt = reg::voxelDownsample(target.points, a.voxel);
  // Errors name the file; "source"/"target" alone would not say which was which.
  const reg::PreparedCloud target_cloud = orThrow(reg::PreparedCloud::create(
      std::move(tgt), po, a.target + " (target" + (a.voxel > 0 ? ", after --voxel)" : ")")));
  const reg::PreparedCloud source_cloud = orThrow(reg::PreparedCloud::create(
      std::move(src), po, a.source + " (source" + (a.voxel > 0 ? ", after --voxel)" : ")")));
  const reg::RegistrationResult r = orThrow(reg::align(target_cloud, source_cloud, init, o));
  const double time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const Eigen::Matrix4d T = r.T_target_source.matrix();
  if (a.json) {
    omnimapper::eval::JsonDocument j;
    j["transform"] = rows(T);
    j["fitness"] = r.fitness;
    j["rmse"] = r.rmse;
    j["iterations"] = r.iterations;
    j["time_ms"] = time_ms;
    j["converged"] = r.converged;
    j["method"] = reg::toString(o.method);
    j["voxel"] = a.voxel;
    j["max_correspondence_distance"] = o.max_correspondence_distance;
    j["source_points"] = source_cloud.size();
    j["target_points"] = target_cloud.size();
    j["source_dropped_nan"] = source.dropped_nan;
    j["target_dropped_nan"] = target.dropped_nan;
    j["inliers"] = r.num_inliers;
    j["degenerate_directions"] = r.degenerate_directions;
    j["covariance"] = rows(r.covariance);
    std::cout << orThrow(omnimapper::eval::dumpJsonReport(j)) << "\n";
    return 0;
  }
  char line[160];
  std::cout << "transform (T_target_source, row-major):\n";
  for (int i = 0; i < 4; ++i) {
    std::snprintf(line, sizeof(line), "  %12.8f %12.8f %12.8f %12.8f\n", T(i, 0), T(i, 1), T(i, 2),
                  T(i, 3));
    std::cout << line;
  }
  std::snprintf(line, sizeof(line), "fitness: %.6f (%zu of %zu source points within %.3g m)\n",
                r.fitness, r.num_inliers, r.num_source, o.max_correspondence_distance);
  std::cout << line;
  std::snprintf(line, sizeof(line), "rmse: %.6f m\n", r.rmse);
  std::cout << line;
  std::cout << "iterations: " << r.iterations << (r.converged ? " (converged)" : " (not converged)")
            << "\n";
  std::snprintf(line, sizeof(line), "time_ms: %.3f\n", time_ms);
  std::cout << line;
  std::cout << "points: source " << source_cloud.size() << ", target " << target_cloud.size()
            << " (method " << reg::toString(o.method) << ", voxel " << a.voxel << " m)\n";
  if (r.degenerate_directions > 0) {
    std::cout << "degenerate directions: " << r.degenerate_directions
              << " (covariance inflated along them)\n";
  }
  return 0;
}

}  // namespace

void registerRegisterCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RegisterArgs>();
  CLI::App* cmd = app.add_subcommand("register", toolCommandDescription("register"));
  cmd->add_option("source", args->source, "source cloud (.pcd, .ply, .bin)")->required();
  cmd->add_option("target", args->target, "target cloud (.pcd, .ply, .bin)")->required();
  cmd->add_option("--method", args->method, "registration method")
      ->check(CLI::IsMember({"gicp", "point_to_plane", "point_to_point"}))
      ->capture_default_str();
  cmd->add_option("--voxel", args->voxel, "voxel-grid downsampling of both clouds, m (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--init", args->init,
                  "initial T_target_source as x,y,z,roll,pitch,yaw (m, rad; R = Rz Ry Rx)");
  cmd->add_option("--max-distance", args->max_distance,
                  "largest correspondence distance, m (also the inlier threshold)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-iterations", args->max_iterations, "iteration cap")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--kernel", args->kernel, "robust kernel")
      ->check(CLI::IsMember({"none", "huber", "cauchy", "geman_mcclure"}))
      ->capture_default_str();
  cmd->add_option("--kernel-scale", args->kernel_scale,
                  "robust kernel width (m; Mahalanobis units for gicp)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--neighbors", args->neighbors, "neighbours for normals / covariances (>= 3)")
      ->check(CLI::Range(3, 1000))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object");
  setGuardedCallback(cmd, exit_code, [args]() { return runRegister(*args); });
}

}  // namespace omnimapper::apps
