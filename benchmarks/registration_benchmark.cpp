// Our GICP (omnimapper::registration) against PCL 1.13's
// pcl::GeneralizedIterativeClosestPoint on the same downsampled clouds, in the
// same process: wall time of the whole registration (k-d trees, per-point
// covariances, optimisation) and the error against the reference transform.
// Plain timing program, not a test (docs/benchmarks.md has the table and
// how to run it on one core: taskset -c 0).
//
//   registration_benchmark [--data DIR] [--voxel 0.2] [--runs 5] [--max-distance 2.0]
//                          [--solver lm|gn]
//
// DIR holds fast_gicp_251371071.pcd (source), fast_gicp_251370668.pcd (target)
// and fast_gicp_relative.txt (T_target_source); default
// $OMNIMAPPER_DATA/pointclouds/lidar_pair_gicp. Each method runs --runs times
// from each initial guess (identity, and the reference perturbed by 0.5 m /
// 10 deg in two directions); the median time is reported.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "omnimapper/registration/cloud_io.h"
#include "omnimapper/registration/registration.h"
#include "omnimapper/registration/voxel_grid.h"

namespace {

namespace fs = std::filesystem;
namespace reg = omnimapper::registration;
constexpr double kPi = 3.14159265358979323846;
reg::Solver g_solver = reg::Solver::kLevenbergMarquardt;  // --solver

struct Outcome {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double ms = 0.0;      // wall
  double cpu_ms = 0.0;  // this thread's CPU time: robust to other processes on a shared machine
  int iterations = 0;
};

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Outcome runOurs(const reg::Points& source, const reg::Points& target, const Eigen::Isometry3d& init,
                double max_distance) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadCpuMs();
  const auto po = reg::PrepareOptions::forMethod(reg::Method::kGicp);
  auto tgt = reg::PreparedCloud::create(target, po, "target");
  auto src = reg::PreparedCloud::create(source, po, "source");
  if (!tgt.ok() || !src.ok()) {
    std::fprintf(stderr, "prepare failed: %s%s\n", tgt.error().c_str(), src.error().c_str());
    std::exit(1);
  }
  reg::RegistrationOptions o;
  o.max_correspondence_distance = max_distance;
  o.solver = g_solver;
  auto r = reg::align(*tgt, *src, init, o);
  if (!r.ok()) {
    std::fprintf(stderr, "align failed: %s\n", r.error().c_str());
    std::exit(1);
  }
  Outcome out;
  out.cpu_ms = threadCpuMs() - c0;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.T = r->T_target_source;
  out.iterations = r->iterations;
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const reg::Points& pts) {
  auto c = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  c->reserve(pts.size());
  for (const auto& p : pts) {
    c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z())));
  }
  return c;
}

Outcome runPcl(const reg::Points& source, const reg::Points& target, const Eigen::Isometry3d& init,
               double max_distance) {
  const auto src = toPcl(source);
  const auto tgt = toPcl(target);
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadCpuMs();
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  // Same neighbourhood size (20) and correspondence distance as ours; PCL's
  // own iteration cap and epsilons otherwise.
  gicp.setCorrespondenceRandomness(20);
  gicp.setMaxCorrespondenceDistance(max_distance);
  gicp.setMaximumIterations(64);
  gicp.setInputSource(src);
  gicp.setInputTarget(tgt);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  gicp.align(aligned, init.matrix().cast<float>());
  Outcome out;
  out.cpu_ms = threadCpuMs() - c0;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.T.matrix() = gicp.getFinalTransformation().cast<double>();
  // PCL 1.13 does not expose the iteration count of GICP's outer loop.
  out.iterations = -1;
  return out;
}

void errors(const Eigen::Isometry3d& ref, const Eigen::Isometry3d& T, double* dt, double* dr) {
  const Eigen::Isometry3d E = ref.inverse() * T;
  *dt = E.translation().norm();
  *dr = Eigen::AngleAxisd(E.linear()).angle() * 180.0 / kPi;
}

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("OMNIMAPPER_DATA");
  fs::path data = fs::path(env && *env ? env : OMNIMAPPER_DATA_DEFAULT) / "pointclouds/lidar_pair_gicp";
  double voxel = 0.2, max_distance = 2.0;
  int runs = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data") data = argv[i + 1];
    else if (a == "--voxel") voxel = std::atof(argv[i + 1]);
    else if (a == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--max-distance") max_distance = std::atof(argv[i + 1]);
    else if (a == "--solver") {
      g_solver = std::string(argv[i + 1]) == "gn" ? reg::Solver::kGaussNewton
                                                  : reg::Solver::kLevenbergMarquardt;
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  auto src_raw = reg::readCloudFile(data / "fast_gicp_251371071.pcd");
  auto tgt_raw = reg::readCloudFile(data / "fast_gicp_251370668.pcd");
  if (!src_raw.ok() || !tgt_raw.ok()) {
    std::fprintf(stderr, "%s%s\n", src_raw.error().c_str(), tgt_raw.error().c_str());
    return 1;
  }
  Eigen::Matrix4d ref_m;
  {
    std::ifstream in(data / "fast_gicp_relative.txt");
    for (int i = 0; i < 16; ++i) in >> ref_m(i / 4, i % 4);
    if (!in) {
      std::fprintf(stderr, "cannot read %s\n", (data / "fast_gicp_relative.txt").c_str());
      return 1;
    }
  }
  const Eigen::Isometry3d ref(ref_m);
  // Both methods get the same downsampled clouds.
  const reg::Points source = reg::voxelDownsample(*src_raw, voxel);
  const reg::Points target = reg::voxelDownsample(*tgt_raw, voxel);
  std::printf("clouds: source %zu -> %zu, target %zu -> %zu points (voxel %.2f m), "
              "max correspondence distance %.2f m, %d runs each\n\n",
              src_raw->size(), source.size(), tgt_raw->size(), target.size(), voxel, max_distance,
              runs);

  struct Init {
    const char* name;
    Eigen::Isometry3d T;
  };
  std::vector<Init> inits = {{"identity", Eigen::Isometry3d::Identity()}};
  for (int k = 0; k < 2; ++k) {
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis = k == 0 ? Eigen::Vector3d(0.2, -0.3, 1.0) : Eigen::Vector3d(1.0, 0.5, -0.4);
    d.linear() = Eigen::AngleAxisd(10.0 * kPi / 180.0, axis.normalized()).toRotationMatrix();
    d.translation() = (k == 0 ? Eigen::Vector3d(1, 1, 0) : Eigen::Vector3d(-1, 0.5, 0.5)).normalized() * 0.5;
    inits.push_back({k == 0 ? "ref (+) 0.5 m, 10 deg (a)" : "ref (+) 0.5 m, 10 deg (b)", ref * d});
  }

  std::printf("| initial guess | ours ms | PCL ms | PCL / ours | ours CPU ms | PCL CPU ms | PCL / ours (CPU) | ours error m / deg | PCL error m / deg | ours iterations |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Init& init : inits) {
    std::vector<double> ours_ms, pcl_ms, ours_cpu, pcl_cpu;
    Outcome ours, pcl;
    for (int r = 0; r < runs; ++r) {
      ours = runOurs(source, target, init.T, max_distance);
      pcl = runPcl(source, target, init.T, max_distance);
      ours_ms.push_back(ours.ms);
      pcl_ms.push_back(pcl.ms);
      ours_cpu.push_back(ours.cpu_ms);
      pcl_cpu.push_back(pcl.cpu_ms);
    }
    double ot, orr, pt, pr;
    errors(ref, ours.T, &ot, &orr);
    errors(ref, pcl.T, &pt, &pr);
    const double om = median(ours_ms), pm = median(pcl_ms);
    const double oc = median(ours_cpu), pc = median(pcl_cpu);
    std::printf("| %s | %.1f | %.1f | %.2fx | %.1f | %.1f | %.2fx | %.4f / %.3f | %.4f / %.3f | %d |\n",
                init.name, om, pm, pm / om, oc, pc, pc / oc, ot, orr, pt, pr, ours.iterations);
  }
  return 0;
}
