// Soak test (label slow): fixed-lag mapping of a long simulated run through
// core::Mapper and the Ceres fixed-lag backend -- odometry (a pose source,
// the whole chain) and a GPS fix every 10th pose, one commit per pose, as
// `omnimapper run` does with backend.mode fixed_lag -- while the resident
// memory is sampled. After a warm-up (the first 10 % of the poses) the RSS
// must stay within 10 % of its warm-up value (issue 14).
//
// Length: OMNIMAPPER_SOAK_POSES poses (default 4000). Issue 14 asks for 10^6
// poses or the longest run that fits in 10 minutes; with the current Mapper
// that is about 4000 poses, because every commit copies the whole
// HighLevelGraph and the committed trajectory into its snapshot (issue 15),
// so the cost per pose grows with the run. The Mapper also keeps every
// factor and pose of the run (about 3 KB a pose), so this test fails today:
// docs/benchmarks.md ("Long fixed-lag runs") has the measurements.
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "test_sources.h"

namespace omnimapper::core {
namespace {

std::size_t residentBytes() {
  // Freed heap pages go back to the kernel first, so RSS counts what is still allocated.
  malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  std::size_t size_pages = 0, resident_pages = 0;
  statm >> size_pages >> resident_pages;
  return resident_pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

std::size_t soakPoses() {
  const char* env = std::getenv("OMNIMAPPER_SOAK_POSES");
  if (env == nullptr || *env == '\0') return 4000;
  return static_cast<std::size_t>(std::max(1000L, std::strtol(env, nullptr, 10)));
}

double mb(std::size_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

TEST(FixedLagSoakTest, ResidentMemoryStaysFlat) {
  const std::size_t poses = soakPoses();
  const std::size_t warm_up = poses / 10;

  BackendOptions b;
  b.mode = BackendMode::kFixedLag;
  b.lag = 50;
  b.window_size = 10;
  b.max_iterations_per_update = 3;
  b.retain_marginalized_estimates = false;
  auto backend = backend::createCeresBackend(b);
  ASSERT_TRUE(backend.ok()) << backend.error();
  MapperOptions o;
  o.dimension = 2;
  auto created = Mapper::create(o, std::move(backend).value());
  ASSERT_TRUE(created.ok()) << created.error();
  Mapper& mapper = **created;
  mapper.addPoseSource(std::make_shared<testing::ExactOdometry>("odom", 2, 0.01));

  std::mt19937_64 rng(14);
  std::normal_distribution<double> gps_noise(0.0, 0.5);
  const NoiseModel gps_sigma = *NoiseModel::isotropic(2, 0.5);
  std::size_t rss_warm = 0, rss_max = 0, rejected = 0;
  for (std::size_t k = 0; k < poses; ++k) {
    const Timestamp t = Timestamp::fromSeconds(0.1 * static_cast<double>(k));
    const Key x = mapper.getSymbolAtTime(t);
    if (k % 10 == 0) {
      const Pose2 truth = testing::groundTruth2(t);
      const Eigen::Vector2d z(truth.x() + gps_noise(rng), truth.y() + gps_noise(rng));
      FactorMetadata meta;
      meta.plugin = "gps";
      ASSERT_TRUE(
          mapper
              .addFactor(
                  std::make_shared<PositionFactor2>(x, z, Eigen::Vector2d::Zero(), gps_sigma), meta)
              .ok());
    }
    auto commit = mapper.commit();
    ASSERT_TRUE(commit.ok()) << "pose " << k << ": " << commit.error();
    if (k + 1 == warm_up) rss_warm = residentBytes();
    if (k + 1 > warm_up && (k + 1) % std::max<std::size_t>(1, poses / 100) == 0) {
      rss_max = std::max(rss_max, residentBytes());
    }
  }
  rss_max = std::max(rss_max, residentBytes());
  rejected = mapper.statistics().factors_rejected;

  // The estimate follows the truth (GPS bounds the drift; 0.5 m fixes).
  const Timestamp t_last = Timestamp::fromSeconds(0.1 * static_cast<double>(poses - 1));
  const auto last = mapper.estimate(*mapper.findSymbolAtTime(t_last));
  ASSERT_TRUE(last.has_value());
  const Pose2 truth = testing::groundTruth2(t_last);
  EXPECT_LT(std::hypot(last->pose2().x() - truth.x(), last->pose2().y() - truth.y()), 1.0);
  EXPECT_EQ(rejected, 0u);

  RecordProperty("rss_warm_mb", std::to_string(mb(rss_warm)));
  RecordProperty("rss_max_mb", std::to_string(mb(rss_max)));
  EXPECT_LE(static_cast<double>(rss_max), 1.10 * static_cast<double>(rss_warm))
      << poses << " poses: RSS " << mb(rss_warm) << " MB after " << warm_up << ", up to "
      << mb(rss_max) << " MB later";
}

}  // namespace
}  // namespace omnimapper::core
