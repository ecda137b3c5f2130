// imu_preintegration on a real Mapper (Ceres): synthetic 200 Hz IMU with
// biases, generated with the zero-order hold the preintegration assumes,
// and position fixes (PositionFactor3, 1 cm) creating the poses. Checks the
// vertex clusters, one ImuFactor + one bias random walk per interval and no
// null motion, the recovered biases and velocities, pose splicing, the
// gap/bad-input policies and the static initialisation.
#include "omnimapper/plugins/imu_preintegration_plugin.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "ceres_mapper.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;

constexpr double kDt = 0.005;  // 200 Hz

struct Truth {
  std::vector<Timestamp> t;                  // per sample
  std::vector<core::NavState> states;        // at each sample stamp
  std::vector<Eigen::Vector3d> gyro, accel;  // measured = true + bias
};

// Motion with varying rotation rate and acceleration, integrated exactly
// under the zero-order hold; the measurements carry `bias`, no noise.
Truth simulate(double seconds, const core::ImuBias& bias, const Eigen::Vector3d& gravity,
               bool moving = true) {
  Truth tr;
  core::NavState s;
  s.T_world_body = core::Pose3(core::expQuaternion(Eigen::Vector3d(0.05, -0.1, 0.7)),
                               Eigen::Vector3d(1.0, 2.0, 1.0));
  s.velocity = moving ? Eigen::Vector3d(0.5, 0.0, 0.1) : Eigen::Vector3d::Zero();
  const int n = static_cast<int>(std::lround(seconds / kDt));
  for (int k = 0; k <= n; ++k) {
    const double tk = k * kDt;
    const double m = moving ? 1.0 : 0.0;
    const Eigen::Vector3d w =
        m * Eigen::Vector3d(0.4 * std::sin(0.7 * tk), 0.3 * std::cos(0.5 * tk),
                            0.4 * std::sin(0.3 * tk + 1.0));
    const Eigen::Vector3d a_world =
        m * Eigen::Vector3d(0.8 * std::sin(0.6 * tk), 0.6 * std::cos(0.4 * tk),
                            0.3 * std::sin(1.1 * tk));
    const Eigen::Matrix3d R = s.T_world_body.rotationMatrix();
    tr.t.push_back(Timestamp(static_cast<std::int64_t>(k) * 5'000'000));
    tr.states.push_back(s);
    tr.gyro.push_back(w + bias.gyro);
    tr.accel.push_back(R.transpose() * (a_world - gravity) + bias.accel);
    const Eigen::Vector3d p =
        s.T_world_body.translation() + s.velocity * kDt + 0.5 * a_world * kDt * kDt;
    s.velocity += a_world * kDt;
    s.T_world_body = core::Pose3(s.T_world_body.rotation() * core::expQuaternion(w * kDt), p);
  }
  return tr;
}

core::ImuBias trueBias() {
  core::ImuBias b;
  b.gyro = Eigen::Vector3d(0.01, -0.008, 0.005);
  b.accel = Eigen::Vector3d(0.1, -0.05, 0.08);
  return b;
}

// An ASL state CSV of the truth every `every` samples, with zero biases
// (the solve must find them).
std::filesystem::path writeGroundTruth(const Truth& tr, int every, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream out(path);
  out << "#timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z, v_x, v_y, v_z, bw_x, bw_y, bw_z, "
         "ba_x, ba_y, ba_z\n";
  out.precision(12);
  for (std::size_t k = 0; k < tr.t.size(); k += every) {
    const auto& s = tr.states[k];
    const Eigen::Quaterniond q = s.T_world_body.rotation();
    const Eigen::Vector3d p = s.T_world_body.translation();
    out << tr.t[k].nanoseconds() << "," << p.x() << "," << p.y() << "," << p.z() << "," << q.w()
        << "," << q.x() << "," << q.y() << "," << q.z() << "," << s.velocity.x() << ","
        << s.velocity.y() << "," << s.velocity.z() << ",0,0,0,0,0,0\n";
  }
  return path;
}

ImuPreintegrationPluginOptions gtOptions(const std::filesystem::path& gt) {
  ImuPreintegrationPluginOptions o;
  o.sensors = {"imu"};
  o.init = ImuPreintegrationPluginOptions::Init::kGroundTruth;
  o.ground_truth = gt;
  o.initial_gyro_bias_sigma = 0.1;
  o.initial_accel_bias_sigma = 1.0;
  return o;
}

struct Rig {
  std::unique_ptr<core::Mapper> mapper;
  std::shared_ptr<ImuPreintegrationPlugin> imu;
};

Rig makeRig(const ImuPreintegrationPluginOptions& o,
            core::AnchorMode anchor = core::AnchorMode::kNone) {
  core::MapperOptions mo;
  mo.dimension = 3;
  mo.anchor = anchor;
  Rig r;
  r.mapper = testing::makeCeresMapper(mo);
  auto p = ImuPreintegrationPlugin::create("imu", o);
  EXPECT_TRUE(p.ok()) << p.error();
  if (!p.ok() || !r.mapper) return r;
  r.imu = std::shared_ptr<ImuPreintegrationPlugin>(std::move(p).value());
  r.mapper->addPoseSource(r.imu);
  EXPECT_TRUE(r.imu->start(*r.mapper).ok());
  return r;
}

void addFix(core::Mapper& mapper, Timestamp t, const Eigen::Vector3d& p) {
  const core::Key k = mapper.getSymbolAtTime(t);
  auto noise = core::NoiseModel::fromSigmas(Eigen::Vector3d::Constant(0.01));
  ASSERT_TRUE(noise.ok());
  core::FactorMetadata meta;
  meta.plugin = "fix";
  ASSERT_TRUE(
      mapper
          .addFactor(std::make_shared<core::PositionFactor3>(k, p, Eigen::Vector3d::Zero(), *noise),
                     meta)
          .ok());
}

std::size_t countEdges(const core::HighLevelGraph& g, const std::string& type) {
  std::size_t n = 0;
  for (const auto& [id, e] : g.edges()) n += e.factor_type == type ? 1 : 0;
  return n;
}

TEST(ImuPreintegrationPluginTest, ClustersFactorsAndRecoveredBiases) {
  const core::ImuBias bias = trueBias();
  const Truth tr = simulate(10.0, bias, core::ImuPreintegrationOptions().gravity);
  Rig rig = makeRig(gtOptions(writeGroundTruth(tr, 20, "imu_plugin_gt.csv")));
  ASSERT_TRUE(rig.imu);
  // A fix every 0.5 s (every 100 samples), fed in time order with the IMU;
  // commits every second as a run would.
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    ASSERT_TRUE(rig.imu->addSample(tr.t[k], tr.gyro[k], tr.accel[k]).ok());
    if (k % 100 == 0) addFix(*rig.mapper, tr.t[k], tr.states[k].T_world_body.translation());
    if (k % 200 == 0) {
      ASSERT_TRUE(rig.mapper->commit().ok());
    }
  }
  ASSERT_TRUE(rig.mapper->finish().ok());
  const core::HighLevelGraph& g = rig.mapper->graph();
  const std::size_t poses = 21;
  EXPECT_EQ(countEdges(g, "ImuPreintegrated"), poses - 1);
  EXPECT_EQ(countEdges(g, "BiasRandomWalk"), poses - 1);
  EXPECT_EQ(rig.mapper->statistics().null_motion_factors, 0u);
  EXPECT_EQ(rig.imu->stats().chains, 1u);
  // Every pose time holds its cluster: pose, velocity, bias.
  for (std::size_t k = 0; k < tr.t.size(); k += 100) {
    const core::VertexCluster* c = g.clusterAt(tr.t[k]);
    ASSERT_NE(c, nullptr) << k;
    EXPECT_EQ(c->keys.size(), 3u) << k;
  }
  // Biases and velocities recovered from zero-bias priors.
  const auto snap = rig.mapper->latestSnapshot();
  ASSERT_TRUE(snap);
  for (std::size_t k = 0; k < tr.t.size(); k += 100) {
    const core::Key x = *rig.mapper->findSymbolAtTime(tr.t[k]);
    const core::Variable* b = snap->estimates.find(core::B(x.index()));
    const core::Variable* v = snap->estimates.find(core::V(x.index()));
    const core::Variable* p = snap->estimates.find(x);
    ASSERT_TRUE(b && v && p);
    const core::ImuBias est = core::ImuBias::fromArray(b->data());
    EXPECT_LT((est.gyro - bias.gyro).norm(), 1e-3) << k;
    EXPECT_LT((est.accel - bias.accel).norm(), 0.02) << k;
    EXPECT_LT((v->value() - tr.states[k].velocity).norm(), 0.02) << k;
    const Eigen::Quaterniond dq =
        p->pose3().rotation().conjugate() * tr.states[k].T_world_body.rotation();
    EXPECT_LT(2.0 * std::asin(std::min(1.0, dq.vec().norm())), 2e-3) << k;
  }
}

TEST(ImuPreintegrationPluginTest, SplicedPoseSplitsTheIntervalOnce) {
  const Truth tr = simulate(4.0, trueBias(), core::ImuPreintegrationOptions().gravity);
  Rig rig = makeRig(gtOptions(writeGroundTruth(tr, 20, "imu_plugin_gt_splice.csv")));
  ASSERT_TRUE(rig.imu);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    ASSERT_TRUE(rig.imu->addSample(tr.t[k], tr.gyro[k], tr.accel[k]).ok());
    if (k % 200 == 0) addFix(*rig.mapper, tr.t[k], tr.states[k].T_world_body.translation());
  }
  ASSERT_TRUE(rig.mapper->commit().ok());
  // A late measurement inside the committed (0, 1 s) interval, between two
  // samples (2.5 ms past a sample: the straddling sample is split). The
  // first interval is re-asked too (its priors move with it).
  const Timestamp late(502'500'000);
  addFix(*rig.mapper, late,
         tr.states[100].T_world_body.translation() + tr.states[100].velocity * 0.0025);
  auto r = rig.mapper->finish();
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r->splices, 1u);
  const core::HighLevelGraph& g = rig.mapper->graph();
  EXPECT_EQ(countEdges(g, "ImuPreintegrated"), 5u);  // poses 0, 0.5025, 1, 2, 3, 4
  EXPECT_EQ(countEdges(g, "BiasRandomWalk"), 5u);
  EXPECT_EQ(rig.mapper->statistics().null_motion_factors, 0u);
  // The velocity and bias priors of the first cluster survive the splice.
  std::size_t priors = 0;
  for (const auto& [id, e] : g.edges()) {
    if (e.factor_type.rfind("Prior", 0) == 0) ++priors;
  }
  EXPECT_EQ(priors, 2u);
  // The spliced state is consistent with the truth.
  const core::Key x = *rig.mapper->findSymbolAtTime(late);
  const auto snap = rig.mapper->latestSnapshot();
  const core::Variable* v = snap->estimates.find(core::V(x.index()));
  ASSERT_NE(v, nullptr);
  EXPECT_LT((v->value() - tr.states[100].velocity).norm(), 0.05);
}

// Issue 12 (flat memory): the plugin's per-pose state (cluster predictions,
// chain priors) is bounded by the sample buffer. Before, it held one entry per
// pose for the whole run: 120 entries here, growing without bound.
TEST(ImuPreintegrationPluginTest, PerPoseStateIsBoundedByTheSampleBuffer) {
  const Truth tr = simulate(60.0, trueBias(), core::ImuPreintegrationOptions().gravity);
  auto o = gtOptions(writeGroundTruth(tr, 20, "imu_plugin_gt_bounded.csv"));
  o.buffer_s = 5.0;  // 10 poses at one fix per 0.5 s
  Rig rig = makeRig(o);
  ASSERT_TRUE(rig.imu);
  std::size_t most = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    ASSERT_TRUE(rig.imu->addSample(tr.t[k], tr.gyro[k], tr.accel[k]).ok());
    if (k % 100 == 0) addFix(*rig.mapper, tr.t[k], tr.states[k].T_world_body.translation());
    if (k % 200 == 0) {
      ASSERT_TRUE(rig.mapper->commit().ok());
      most = std::max(most, rig.imu->stats().cached_states);
    }
  }
  ASSERT_TRUE(rig.mapper->finish().ok());
  // 5 s of poses at 2 Hz, plus the newest link's end and a commit's slack.
  EXPECT_LE(most, 14u);
  EXPECT_LE(rig.imu->stats().cached_states, 14u);
  // Every interval was still preintegrated (pruning drops nothing live).
  EXPECT_EQ(countEdges(rig.mapper->graph(), "ImuPreintegrated"), 120u);
  EXPECT_EQ(rig.mapper->statistics().null_motion_factors, 0u);
  EXPECT_EQ(rig.imu->stats().chains, 1u);
  // And the estimate is still right at the end (biases recovered).
  const auto snap = rig.mapper->latestSnapshot();
  ASSERT_TRUE(snap);
  const core::Key x = *rig.mapper->findSymbolAtTime(tr.t.back());
  const core::Variable* b = snap->estimates.find(core::B(x.index()));
  ASSERT_NE(b, nullptr);
  EXPECT_LT((core::ImuBias::fromArray(b->data()).gyro - trueBias().gyro).norm(), 1e-3);
}

TEST(ImuPreintegrationPluginTest, GapBreaksThePreintegration) {
  const Truth tr = simulate(4.0, trueBias(), core::ImuPreintegrationOptions().gravity);
  auto o = gtOptions(writeGroundTruth(tr, 20, "imu_plugin_gt_gap.csv"));
  o.max_gap_s = 1.0;
  Rig rig = makeRig(o);
  ASSERT_TRUE(rig.imu);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    // No samples in (1.5 s, 2.8 s): a 1.3 s gap.
    if (k > 300 && k < 560) continue;
    ASSERT_TRUE(rig.imu->addSample(tr.t[k], tr.gyro[k], tr.accel[k]).ok());
    if (k % 200 == 0) addFix(*rig.mapper, tr.t[k], tr.states[k].T_world_body.translation());
  }
  ASSERT_TRUE(rig.mapper->finish().ok());
  const core::HighLevelGraph& g = rig.mapper->graph();
  // Fixes (poses) at 0, 1, 3 and 4 s (none in the gap): (0,1) and (3,4)
  // are preintegrated, (1,3) holds the gap and gets the null motion.
  EXPECT_EQ(countEdges(g, "ImuPreintegrated"), 2u);
  EXPECT_EQ(rig.mapper->statistics().null_motion_factors, 1u);
  EXPECT_GE(rig.imu->stats().gaps, 1u);
  EXPECT_EQ(rig.imu->stats().chains, 2u);
  EXPECT_NEAR(rig.imu->stats().max_gap_s, 1.3, 1e-6);
}

TEST(ImuPreintegrationPluginTest, BadSamplesFailOrAreSkipped) {
  ImuPreintegrationPluginOptions o;
  o.sensors = {"imu"};
  o.gyro_saturation = 5.0;
  o.accel_saturation = 100.0;
  Rig rig = makeRig(o);
  ASSERT_TRUE(rig.imu);
  const Eigen::Vector3d w(0.1, 0.0, 0.0), a(0.0, 0.0, 9.81);
  ASSERT_TRUE(rig.imu->addSample(Timestamp(1000), w, a, "data.csv:2").ok());
  const Eigen::Vector3d nan(std::nan(""), 0.0, 0.0);
  const core::Status s1 = rig.imu->addSample(Timestamp(2000), nan, a, "data.csv:3");
  ASSERT_FALSE(s1.ok());
  EXPECT_NE(s1.message().find("data.csv:3"), std::string::npos) << s1.message();
  EXPECT_NE(s1.message().find("non-finite"), std::string::npos) << s1.message();
  const core::Status s2 = rig.imu->addSample(Timestamp(1000), w, a, "data.csv:4");
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("not after"), std::string::npos) << s2.message();
  const core::Status s3 =
      rig.imu->addSample(Timestamp(3000), Eigen::Vector3d(5.0, 0, 0), a, "data.csv:5");
  ASSERT_FALSE(s3.ok());
  EXPECT_NE(s3.message().find("gyro saturated"), std::string::npos) << s3.message();
  const core::Status s4 =
      rig.imu->addSample(Timestamp(3000), w, Eigen::Vector3d(0, -120, 0), "data.csv:6");
  ASSERT_FALSE(s4.ok());
  EXPECT_NE(s4.message().find("accelerometer saturated"), std::string::npos) << s4.message();
  EXPECT_EQ(rig.imu->stats().samples, 1u);

  o.error_policy = ImuPreintegrationPluginOptions::Policy::kSkip;
  Rig skip = makeRig(o);
  ASSERT_TRUE(skip.imu);
  EXPECT_TRUE(skip.imu->addSample(Timestamp(1000), w, a).ok());
  EXPECT_TRUE(skip.imu->addSample(Timestamp(2000), nan, a).ok());
  EXPECT_TRUE(skip.imu->addSample(Timestamp(500), w, a).ok());
  EXPECT_TRUE(skip.imu->addSample(Timestamp(3000), w, a).ok());
  EXPECT_EQ(skip.imu->stats().samples, 2u);
  EXPECT_EQ(skip.imu->stats().skipped, 2u);
}

TEST(ImuPreintegrationPluginTest, OptionsAreValidated) {
  core::ParameterMap p("plugins[0].params");
  const auto none = ImuPreintegrationPlugin::optionsFrom(p);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("exactly one IMU sensor"), std::string::npos) << none.error();
  p.set("sensors", std::string("imu"), 3);
  p.set("noise_inflaton", 2.0, 4);
  const auto typo = ImuPreintegrationPlugin::optionsFrom(p);
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().find("noise_inflation"), std::string::npos) << typo.error();
  core::ParameterMap q("plugins[0].params");
  q.set("sensors", std::string("imu"), 3);
  auto o = ImuPreintegrationPlugin::optionsFrom(q);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_TRUE(o->validate().ok());
  o->init = ImuPreintegrationPluginOptions::Init::kGroundTruth;
  EXPECT_FALSE(o->validate().ok());  // no ground-truth file
  o->init = ImuPreintegrationPluginOptions::Init::kStatic;
  o->initial_position_sigma = 1.0;  // without a rotation sigma
  EXPECT_FALSE(o->validate().ok());
  o->initial_position_sigma = 0.0;
  o->noise_inflation = 10.0;
  EXPECT_DOUBLE_EQ(o->effectiveImu().gyro_noise_density, 10.0 * o->imu.gyro_noise_density);
  EXPECT_DOUBLE_EQ(o->effectiveImu().gyro_random_walk, o->imu.gyro_random_walk);
  // A missing ground-truth file is an error at create().
  auto gt = gtOptions("/nonexistent/gt.csv");
  EXPECT_FALSE(ImuPreintegrationPlugin::create("imu", gt).ok());
}

TEST(ImuPreintegrationPluginTest, StaticInitAlignsGravityAndFindsTheGyroBias) {
  const core::ImuBias bias = trueBias();
  core::ImuBias gyro_only;
  gyro_only.gyro = bias.gyro;
  const Truth tr = simulate(3.0, gyro_only, core::ImuPreintegrationOptions().gravity, false);
  ImuPreintegrationPluginOptions o;
  o.sensors = {"imu"};
  o.static_window_s = 1.0;
  o.pose_period_s = 0.5;
  Rig rig = makeRig(o, core::AnchorMode::kConstant);  // no fixes: hold the first pose
  ASSERT_TRUE(rig.imu);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    ASSERT_TRUE(rig.imu->addSample(tr.t[k], tr.gyro[k], tr.accel[k]).ok());
  }
  ASSERT_TRUE(rig.mapper->finish().ok());
  EXPECT_EQ(countEdges(rig.mapper->graph(), "ImuPreintegrated"), 6u);  // poses every 0.5 s
  const core::Key x0 = *rig.mapper->findSymbolAtTime(tr.t[0]);
  const auto snap = rig.mapper->latestSnapshot();
  const core::Pose3 T = snap->estimates.find(x0)->pose3();
  // Roll and pitch: the world's up axis seen in the body is the truth's
  // (yaw is unobservable at rest and stays the Mapper's).
  const Eigen::Vector3d z_est = T.rotation().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z_true =
      tr.states[0].T_world_body.rotation().conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, z_est.dot(z_true))), 1e-4);
  const core::ImuBias est =
      core::ImuBias::fromArray(snap->estimates.find(core::B(x0.index()))->data());
  EXPECT_LT((est.gyro - bias.gyro).norm(), 1e-4);
  // At rest the whole time.
  EXPECT_LT(snap->estimates.find(core::V(x0.index()))->value().norm(), 1e-3);
}

}  // namespace
}  // namespace omnimapper::plugins
