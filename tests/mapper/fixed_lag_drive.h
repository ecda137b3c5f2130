// A long planar fixed-lag run through core::Mapper and the Ceres backend, as
// `omnimapper run` drives it with backend.mode fixed_lag: exact odometry as
// the pose source, a GPS fix every 10th pose, one commit per pose, 0.1 s
// apart. Shared by the bounded-history unit tests and the soak test.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <random>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "test_sources.h"

namespace omnimapper::testing {

inline core::BackendOptions fixedLagBackendOptions(int lag, bool retain) {
  core::BackendOptions b;
  b.mode = core::BackendMode::kFixedLag;
  b.lag = lag;
  b.window_size = 10;
  b.max_iterations_per_update = 3;
  b.retain_marginalized_estimates = retain;
  return b;
}

/// A 2D mapper with ExactOdometry on a fixed-lag backend.
inline std::unique_ptr<core::Mapper> makeFixedLagMapper(int lag, bool retain,
                                                        core::HistoryMode history) {
  auto backend = backend::createCeresBackend(fixedLagBackendOptions(lag, retain));
  EXPECT_TRUE(backend.ok()) << backend.error();
  core::MapperOptions o;
  o.dimension = 2;
  o.history = history;
  auto created = core::Mapper::create(o, std::move(backend).value());
  EXPECT_TRUE(created.ok()) << created.error();
  if (!created.ok()) return nullptr;
  (*created)->addPoseSource(std::make_shared<ExactOdometry>("odom", 2, 0.01));
  return std::move(created).value();
}

inline core::Timestamp drivenStamp(std::size_t k) {
  return core::Timestamp::fromSeconds(0.1 * static_cast<double>(k));
}

/// Poses first..last-1: a pose per 0.1 s, a 0.5 m GPS fix on every 10th,
/// a commit after each; `after_commit(k)` runs after pose k's commit.
inline void drivePoses(core::Mapper& mapper, std::size_t first, std::size_t last,
                       std::mt19937_64& rng,
                       const std::function<void(std::size_t)>& after_commit = {}) {
  std::normal_distribution<double> gps_noise(0.0, 0.5);
  const core::NoiseModel gps_sigma = *core::NoiseModel::isotropic(2, 0.5);
  for (std::size_t k = first; k < last; ++k) {
    const core::Timestamp t = drivenStamp(k);
    const core::Key x = mapper.getSymbolAtTime(t);
    if (k % 10 == 0) {
      const core::Pose2 truth = groundTruth2(t);
      const Eigen::Vector2d z(truth.x() + gps_noise(rng), truth.y() + gps_noise(rng));
      core::FactorMetadata meta;
      meta.plugin = "gps";
      ASSERT_TRUE(mapper
                      .addFactor(std::make_shared<core::PositionFactor2>(
                                     x, z, Eigen::Vector2d::Zero(), gps_sigma),
                                 meta)
                      .ok());
    }
    auto commit = mapper.commit();
    ASSERT_TRUE(commit.ok()) << "pose " << k << ": " << commit.error();
    if (after_commit) after_commit(k);
  }
}

}  // namespace omnimapper::testing
