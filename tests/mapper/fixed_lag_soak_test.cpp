// Soak test (label slow): long fixed-lag runs through core::Mapper (bounded
// history, the default with a fixed-lag backend) and the Ceres backend
// (issues 14 and 15). Two figures of one process, so machine load cancels:
//   - cost per pose: the CPU time per pose of a 20 000-pose run must stay
//     within 1.5x of a 1000-pose run's;
//   - memory: after a warm-up (the first 10 % of the poses) the resident
//     memory may grow by at most 10 % plus what the retired poses take
//     (MapSnapshot::frozen, sizeof(FrozenPose) each plus chunk overhead:
//     the trajectory itself, which a run must keep to write it).
// OMNIMAPPER_SOAK_POSES sets the long run's length (default 20 000).
#include <gtest/gtest.h>
#include <malloc.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>

#include "fixed_lag_drive.h"
#include "process_usage.h"

namespace omnimapper::core {
namespace {

using omnimapper::testing::residentBytes;

double cpuSeconds() { return omnimapper::testing::cpuSeconds(CLOCK_PROCESS_CPUTIME_ID); }

std::size_t soakPoses() {
  const char* env = std::getenv("OMNIMAPPER_SOAK_POSES");
  if (env == nullptr || *env == '\0') return 20000;
  return static_cast<std::size_t>(std::max(2000L, std::strtol(env, nullptr, 10)));
}

double mb(std::size_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

struct SoakRun {
  double cpu_per_pose_s = 0.0;  ///< over the poses after the warm-up
  std::size_t rss_warm = 0, rss_max = 0;
  std::size_t retired_after_warm_up = 0;
  std::size_t rejected = 0;
  double final_error_m = 0.0;
};

SoakRun soak(std::size_t poses) {
  SoakRun r;
  const std::size_t warm_up = poses / 10;
  auto mapper = testing::makeFixedLagMapper(50, /*retain=*/false, HistoryMode::kAuto);
  if (!mapper) return r;
  std::mt19937_64 rng(14);
  testing::drivePoses(*mapper, 0, warm_up, rng);
  r.rss_warm = residentBytes();
  const std::size_t retired_warm = mapper->statistics().retired_poses;
  const double t0 = cpuSeconds();
  const std::size_t every = std::max<std::size_t>(1, poses / 50);
  double sampling_s = 0.0;  // malloc_trim is not the mapper's cost
  testing::drivePoses(*mapper, warm_up, poses, rng, [&](std::size_t k) {
    if ((k + 1) % every != 0) return;
    const double s0 = cpuSeconds();
    r.rss_max = std::max(r.rss_max, residentBytes());
    sampling_s += cpuSeconds() - s0;
  });
  r.cpu_per_pose_s = (cpuSeconds() - t0 - sampling_s) / static_cast<double>(poses - warm_up);
  r.rss_max = std::max(r.rss_max, residentBytes());
  const MapperStatistics stats = mapper->statistics();
  r.retired_after_warm_up = stats.retired_poses - retired_warm;
  r.rejected = stats.factors_rejected;
  // The estimate follows the truth (GPS bounds the drift; 0.5 m fixes).
  const Timestamp t_last = testing::drivenStamp(poses - 1);
  const auto last = mapper->estimate(*mapper->findSymbolAtTime(t_last));
  const Pose2 truth = testing::groundTruth2(t_last);
  r.final_error_m = last ? std::hypot(last->pose2().x() - truth.x(), last->pose2().y() - truth.y())
                         : 1e9;
  return r;
}

TEST(FixedLagSoakTest, CostAndMemoryPerPoseStayFlat) {
  const std::size_t poses = soakPoses();
  const SoakRun short_run = soak(1000);
  const SoakRun long_run = soak(poses);
  ASSERT_GT(short_run.cpu_per_pose_s, 0.0);

  for (const SoakRun* r : {&short_run, &long_run}) {
    EXPECT_LT(r->final_error_m, 1.0);
    EXPECT_EQ(r->rejected, 0u);
  }

  const double ratio = long_run.cpu_per_pose_s / short_run.cpu_per_pose_s;
  RecordProperty("cpu_ms_per_pose_1k", std::to_string(1e3 * short_run.cpu_per_pose_s));
  RecordProperty("cpu_ms_per_pose_long", std::to_string(1e3 * long_run.cpu_per_pose_s));
  RecordProperty("rss_warm_mb", std::to_string(mb(long_run.rss_warm)));
  RecordProperty("rss_max_mb", std::to_string(mb(long_run.rss_max)));
  EXPECT_LE(ratio, 1.5) << "CPU per pose: " << 1e3 * short_run.cpu_per_pose_s << " ms at 1000 poses, "
                        << 1e3 * long_run.cpu_per_pose_s << " ms at " << poses << " poses";

  // The retired trajectory is the one thing that grows, by design.
  const double frozen_bytes =
      static_cast<double>(long_run.retired_after_warm_up) *
      (sizeof(FrozenPose) + 2.0 * sizeof(std::pair<Key, std::uint32_t>));
  EXPECT_LE(static_cast<double>(long_run.rss_max),
            1.10 * static_cast<double>(long_run.rss_warm) + frozen_bytes)
      << poses << " poses: RSS " << mb(long_run.rss_warm) << " MB after " << poses / 10
      << ", up to " << mb(long_run.rss_max) << " MB later (retired poses: "
      << mb(static_cast<std::size_t>(frozen_bytes)) << " MB)";
}

}  // namespace
}  // namespace omnimapper::core
