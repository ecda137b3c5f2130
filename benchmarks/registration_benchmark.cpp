// Our GICP (omnimapper::registration) against PCL 1.13's
// pcl::GeneralizedIterativeClosestPoint on the same downsampled clouds, in the
// same process: wall time of the whole registration (k-d trees, per-point
// covariances, optimisation) and the error against the reference transform.
// Plain timing program, not a test (docs/benchmarks.md has the table and
// how to run it on one core: taskset -c 0).
//
//   registration_benchmark [--data DIR] [--voxel 0.2] [--runs 5] [--max-distance 2.0]
//                          [--solver lm|gn] [--kernel cauchy] [--kernel-scale 0.25]
//                          [--inner 10]
//
// Ours runs in two configurations: "plain" (the library defaults: no kernel,
// one update per search) and "robust" (the given kernel after an unweighted
// warm-up, up to --inner updates per search, Gauss-Newton).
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
reg::Solver g_solver = reg::Solver::kLevenbergMarquardt;  // --solver (plain)
reg::Kernel g_kernel = reg::Kernel::kCauchy;              // --kernel (robust)
double g_kernel_scale = 0.25;                             // --kernel-scale
int g_inner = 10;                                         // --inner

struct Outcome {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double ms = 0.0;      // wall
  double cpu_ms = 0.0;  // this thread's CPU time: robust to other processes on a shared machine
  int iterations = 0;
  int updates = 0;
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
                double max_distance, bool robust) {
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
  if (robust) {
    o.solver = reg::Solver::kGaussNewton;
    o.kernel = g_kernel;
    o.kernel_scale = g_kernel_scale;
    o.kernel_warmup = true;
    o.max_inner_iterations = g_inner;
    o.reuse_distance = 1.0;
  }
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
  out.updates = r->updates;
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
  fs::path data =
      fs::path(env && *env ? env : OMNIMAPPER_DATA_DEFAULT) / "pointclouds/lidar_pair_gicp";
  double voxel = 0.2, max_distance = 2.0;
  int runs = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data")
      data = argv[i + 1];
    else if (a == "--voxel")
      voxel = std::atof(argv[i + 1]);
    else if (a == "--runs")
      runs = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--max-distance")
      max_distance = std::atof(argv[i + 1]);
    else if (a == "--kernel-scale")
      g_kernel_scale = std::atof(argv[i + 1]);
    else if (a == "--inner")
      g_inner = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--kernel") {
      auto k = reg::parseKernel(argv[i + 1]);
      if (!k.ok()) {
        std::fprintf(stderr, "%s\n", k.error().c_str());
        return 2;
      }
      g_kernel = *k;
    } else if (a == "--solver") {
      g_solver = std::string(argv[i + 1]) == "gn" ? reg::Solver::kGaussNewton
                                                  : reg::Solver::kLevenbergMarquardt;
    } else {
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
  std::printf(
      "clouds: source %zu -> %zu, target %zu -> %zu points (voxel %.2f m), "
      "max correspondence distance %.2f m, %d runs each\n\n",
      src_raw->size(), source.size(), tgt_raw->size(), target.size(), voxel, max_distance, runs);

  struct Init {
    const char* name;
    Eigen::Isometry3d T;
  };
  std::vector<Init> inits = {{"identity", Eigen::Isometry3d::Identity()}};
  for (int k = 0; k < 2; ++k) {
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis =
        k == 0 ? Eigen::Vector3d(0.2, -0.3, 1.0) : Eigen::Vector3d(1.0, 0.5, -0.4);
    d.linear() = Eigen::AngleAxisd(10.0 * kPi / 180.0, axis.normalized()).toRotationMatrix();
    d.translation() =
        (k == 0 ? Eigen::Vector3d(1, 1, 0) : Eigen::Vector3d(-1, 0.5, 0.5)).normalized() * 0.5;
    inits.push_back({k == 0 ? "ref (+) 0.5 m, 10 deg (a)" : "ref (+) 0.5 m, 10 deg (b)", ref * d});
  }

  std::printf(
      "robust = %s kernel, scale %.3g, after an unweighted warm-up, up to %d updates per "
      "search, Gauss-Newton. Times are medians; ratio = PCL / ours.\n\n",
      reg::toString(g_kernel), g_kernel_scale, g_inner);
  std::printf(
      "| initial guess | PCL CPU ms (wall) | PCL error m / deg | plain CPU ms (wall) | "
      "PCL / plain | plain error m / deg | plain searches / updates | robust CPU ms (wall) | "
      "PCL / robust | robust error m / deg | robust searches / updates |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Init& init : inits) {
    std::vector<double> wall[3], cpu[3];
    Outcome out[3];  // PCL, plain, robust
    for (int r = 0; r < runs; ++r) {
      out[0] = runPcl(source, target, init.T, max_distance);
      out[1] = runOurs(source, target, init.T, max_distance, false);
      out[2] = runOurs(source, target, init.T, max_distance, true);
      for (int k = 0; k < 3; ++k) {
        wall[k].push_back(out[k].ms);
        cpu[k].push_back(out[k].cpu_ms);
      }
    }
    double et[3], er[3], c[3], w[3];
    for (int k = 0; k < 3; ++k) {
      errors(ref, out[k].T, &et[k], &er[k]);
      c[k] = median(cpu[k]);
      w[k] = median(wall[k]);
    }
    std::printf(
        "| %s | %.1f (%.1f) | %.4f / %.3f | %.1f (%.1f) | %.2fx | %.4f / %.3f | %d / %d | "
        "%.1f (%.1f) | %.2fx | %.4f / %.3f | %d / %d |\n",
        init.name, c[0], w[0], et[0], er[0], c[1], w[1], c[0] / c[1], et[1], er[1],
        out[1].iterations, out[1].updates, c[2], w[2], c[0] / c[2], et[2], er[2], out[2].iterations,
        out[2].updates);
  }
  return 0;
}
