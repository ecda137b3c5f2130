// rgbd_odometry's loop-closure stage on rendered scenes (rgbd_scene.h):
// ORB + PnP RANSAC + dense refinement recovers a known relative pose, rejects
// another place, survives frames without colour or depth; the plugin loses
// tracking across a time gap and a loop closure joins the two groups again.
#include "omnimapper/plugins/rgbd_loop_closure.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../plugin_test_context.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/plugins/rgbd_odometry.h"
#include "rgbd_scene.h"

namespace omnimapper::plugins {
namespace {

using core::Pose3;
using ::testing::HasSubstr;

RgbdOdometryOptions geometricOptions() {
  RgbdOdometryOptions o;
  o.sensors = {"rgbd"};
  o.stride = 4;
  o.photometric_sigma = 0.0;
  o.loop.enabled = true;
  return o;
}

Pose3 viewA() {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
               Eigen::Vector3d(0.2, 0.1, -0.3));
}
// 10 cm and 12 deg from A: a revisit from a slightly different viewpoint.
Pose3 viewB() {
  return viewA() * Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(
                             12.0 * M_PI / 180.0, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())),
                         Eigen::Vector3d(0.08, -0.03, 0.05));
}

double angleDeg(const Pose3& T) {
  return 2.0 * std::acos(std::min(1.0, std::abs(T.rotation().w()))) * 180.0 / M_PI;
}

struct Prepared {
  std::shared_ptr<core::RgbdFrame> frame;
  PlaceFeatures features;
  std::shared_ptr<DepthKeyframe> depth;
};
Prepared prepare(const Pose3& T, std::uint32_t seed, const RgbdOdometryOptions& o) {
  Prepared p;
  p.frame = test::renderBoxRoom(T, seed);
  p.features = extractPlaceFeatures(*p.frame, o.loop.orb_features, o.min_depth, o.max_depth);
  p.depth = std::make_shared<DepthKeyframe>(p.frame->depth, core::Image(), p.frame->intrinsics, o);
  return p;
}

TEST(RgbdLoopClosureTest, VerificationRecoversAKnownRelativePose) {
  const RgbdOdometryOptions o = geometricOptions();
  const Prepared a = prepare(viewA(), 1, o), b = prepare(viewB(), 1, o);
  EXPECT_GT(a.features.withDepth(), 300u);
  const LoopVerification v =
      verifyLoop(a.features, *a.depth, b.features, *b.depth, a.frame->intrinsics, o.loop, o);
  ASSERT_TRUE(v.ok) << v.failure;
  EXPECT_GE(v.inliers, o.loop.min_inliers);
  const Pose3 truth = viewA().between(viewB());
  const Pose3 err = truth.between(v.T_ref_query);
  EXPECT_LT(err.translation().norm(), 0.005);
  EXPECT_LT(angleDeg(err), 0.3);
  // PnP alone is already close; the dense step is not worse.
  const Pose3 pnp_err = truth.between(v.T_ref_query_pnp);
  EXPECT_LT(pnp_err.translation().norm(), 0.03);
  EXPECT_GT(v.overlap, 0.5);
}

TEST(RgbdLoopClosureTest, AnotherPlaceIsRejected) {
  const RgbdOdometryOptions o = geometricOptions();
  // Same geometry, another texture: the dense alignment alone would accept
  // it. Chance ORB matches between two random block textures can pass the
  // ratio test (a few dozen), but they agree on no rigid motion: PnP RANSAC
  // finds (almost) no inliers.
  const Prepared a = prepare(viewA(), 1, o), b = prepare(viewB(), 2, o);
  const LoopVerification v =
      verifyLoop(a.features, *a.depth, b.features, *b.depth, a.frame->intrinsics, o.loop, o);
  EXPECT_FALSE(v.ok);
  EXPECT_LT(v.inliers, 10) << v.failure;
  EXPECT_THAT(v.failure, ::testing::AnyOf(HasSubstr("ORB matches"), HasSubstr("PnP inliers")));
}

TEST(RgbdLoopClosureTest, FramesWithoutColourOrDepthGiveNoFeaturesAndNoLoop) {
  const RgbdOdometryOptions o = geometricOptions();
  const Prepared a = prepare(viewA(), 1, o);
  core::RgbdFrame no_color = *a.frame;
  no_color.color = core::Image();
  EXPECT_TRUE(extractPlaceFeatures(no_color, 1000, 0.1, 10.0).pixels.empty());
  core::RgbdFrame wrong_size = *a.frame;
  wrong_size.color.width = 320;  // colour and depth disagree: not used
  EXPECT_TRUE(extractPlaceFeatures(wrong_size, 1000, 0.1, 10.0).pixels.empty());
  core::RgbdFrame no_depth = *a.frame;
  std::fill(no_depth.depth.depth.begin(), no_depth.depth.depth.end(),
            std::numeric_limits<float>::quiet_NaN());
  const PlaceFeatures f = extractPlaceFeatures(no_depth, 1000, 0.1, 10.0);
  EXPECT_FALSE(f.pixels.empty());
  EXPECT_EQ(f.withDepth(), 0u);
  const DepthKeyframe empty(no_depth.depth, core::Image(), no_depth.intrinsics, o);
  // The new frame has no depth: no ref point is matched... and as a ref it
  // has none with depth, so nothing matches at all.
  const LoopVerification v =
      verifyLoop(f, empty, a.features, *a.depth, a.frame->intrinsics, o.loop, o);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.matches, 0);
}

// Feeds frames at `stamps_s` rendered from `poses` to the plugin.
void feed(RgbdOdometryPlugin& plugin, const std::vector<double>& stamps_s,
          const std::vector<Pose3>& poses, std::uint32_t seed, core::ElementId* id) {
  for (std::size_t i = 0; i < poses.size(); ++i) {
    core::Element e;
    e.id = (*id)++;
    e.sensor = "rgbd";
    e.stamp = core::Timestamp::fromSeconds(stamps_s[i]);
    e.raw = test::renderBoxRoom(poses[i], seed);
    ASSERT_TRUE(plugin.process(e).ok());
  }
}

std::vector<Pose3> wobble(const Pose3& T) {
  const Pose3 step(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())),
                   Eigen::Vector3d(0.01, 0.0, 0.005));
  return {T, T * step, T * step * step};
}

TEST(RgbdLoopClosureTest, PluginLosesTrackingAcrossAGapAndClosesTheLoop) {
  RgbdOdometryOptions o = geometricOptions();
  o.keyframe_distance = 0.005;  // every frame a keyframe
  o.attach_keyframes = true;
  auto plugin = RgbdOdometryPlugin::create("vo", o);
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  test::FakeMapperContext context(3);
  ASSERT_TRUE((*plugin)->start(context).ok());
  core::ElementId id = 0;
  feed(**plugin, {0.0, 0.1, 0.2}, wobble(viewA()), 1, &id);
  feed(**plugin, {30.0, 30.1, 30.2}, wobble(viewB()), 1, &id);
  (*plugin)->stop();
  EXPECT_EQ((*plugin)->trackingLost(), 1u);  // the 29.8 s gap
  EXPECT_EQ((*plugin)->keyframes(), 6u);
  EXPECT_EQ(context.attached().size(), 6u);  // attach_keyframes
  std::size_t odometry = 0, loops = 0;
  const auto poses = context.poses();
  for (const auto& f : context.factors()) {
    if (!f.metadata.loop_closure) {
      ++odometry;
      continue;
    }
    ++loops;
    auto between = std::dynamic_pointer_cast<const core::BetweenPose3Factor>(f.factor);
    ASSERT_TRUE(between);
    EXPECT_FALSE(between->robustKernel().isNone());
    // The truth: keyframe i of group A to keyframe j of group B.
    Pose3 Ti, Tj;
    const auto a = wobble(viewA()), b = wobble(viewB());
    int found = 0;
    std::size_t index = 0;
    for (const auto& [t, key] : poses) {
      const Pose3 T = index < 3 ? a[index] : b[index - 3];
      if (key == between->keys()[0]) Ti = T, ++found;
      if (key == between->keys()[1]) Tj = T, ++found;
      ++index;
    }
    ASSERT_EQ(found, 2);
    const Pose3 err = Ti.between(Tj).between(between->measurement());
    EXPECT_LT(err.translation().norm(), 0.01);
    EXPECT_LT(angleDeg(err), 0.5);
  }
  EXPECT_EQ(odometry, 4u);  // 2 + 2 within the groups, none across the gap
  EXPECT_GE(loops, 1u);
  EXPECT_EQ(loops, (*plugin)->loopClosures());
}

TEST(RgbdLoopClosureTest, NoLoopToAnotherPlaceOrWhenDisabled) {
  for (bool enabled : {true, false}) {
    RgbdOdometryOptions o = geometricOptions();
    o.loop.enabled = enabled;
    o.keyframe_distance = 0.005;
    auto plugin = RgbdOdometryPlugin::create("vo", o);
    ASSERT_TRUE(plugin.ok());
    test::FakeMapperContext context(3);
    ASSERT_TRUE((*plugin)->start(context).ok());
    core::ElementId id = 0;
    feed(**plugin, {0.0, 0.1, 0.2}, wobble(viewA()), 1, &id);
    // Enabled: another texture (another place). Disabled: the same place.
    feed(**plugin, {30.0, 30.1, 30.2}, wobble(viewB()), enabled ? 3 : 1, &id);
    EXPECT_EQ((*plugin)->trackingLost(), 1u);
    EXPECT_EQ((*plugin)->loopClosures(), 0u);
    for (const auto& f : context.factors()) EXPECT_FALSE(f.metadata.loop_closure);
  }
}

TEST(RgbdLoopClosureTest, LoopOptionsComeFromTheSchema) {
  core::ParameterMap p;
  p.set("sensors", "rgbd");
  p.set("loop_closure", true);
  p.set("loop_min_inliers", 50);
  p.set("loop_robust", "huber:2");
  p.set("loop_max_pnp_disagreement_deg", 3.0);
  auto o = RgbdOdometryPlugin::optionsFrom(p);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_TRUE(o->loop.enabled);
  EXPECT_EQ(o->loop.min_inliers, 50);
  EXPECT_EQ(o->loop.robust.type(), core::RobustKernel::Type::kHuber);
  EXPECT_NEAR(o->loop.max_pnp_disagreement_rotation, 3.0 * M_PI / 180.0, 1e-12);
  p.set("loop_min_inliers", 2);
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(p).error(), HasSubstr("loop_min_inliers"));
  p.set("loop_min_inliers", 50);
  p.set("loop_robust", "tukey:1");
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(p).error(), HasSubstr("loop_robust"));
}

}  // namespace
}  // namespace omnimapper::plugins
