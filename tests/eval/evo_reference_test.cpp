// Dataset test: the evaluator reproduces evo's own saved results
// (../shared/data/trajectories/evo_reference_results, from evo's test/data/res_files)
// on the same inputs, KITTI 00 ORB-SLAM vs ground truth, to 1e-4 relative.
//
// The settings come from the *_info.json titles:
//  * orb_ape: "APE w.r.t. translation part (m) (with SE(3) Umeyama alignment)"
//  * orb_rpe: "RPE w.r.t. translation part (m) for delta = 10.0 (m) using consecutive
//    pairs (not aligned)"
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"
#include "test_data.h"

namespace omnimapper::eval {
namespace {

using omnimapper::testing::dataPath;

std::string slurp(const std::string& relative) {
  std::ifstream in(dataPath(relative));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The numbers of a flat JSON object {"key": number, ...} (evo's stats files).
std::map<std::string, double> flatJsonNumbers(const std::string& text) {
  std::map<std::string, double> out;
  std::size_t pos = 0;
  while ((pos = text.find('"', pos)) != std::string::npos) {
    const std::size_t end = text.find('"', pos + 1);
    const std::string key = text.substr(pos + 1, end - pos - 1);
    const std::size_t colon = text.find(':', end);
    char* stop = nullptr;
    const double v = std::strtod(text.c_str() + colon + 1, &stop);
    out[key] = v;
    pos = static_cast<std::size_t>(stop - text.c_str());
  }
  return out;
}

void expectRelative(double actual, double expected, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), 1e-4 * std::abs(expected))
      << what << ": " << actual << " vs evo " << expected;
}

void expectStats(const ErrorStats& s, const std::map<std::string, double>& ref) {
  ASSERT_EQ(ref.size(), 7u);
  expectRelative(s.rmse, ref.at("rmse"), "rmse");
  expectRelative(s.mean, ref.at("mean"), "mean");
  expectRelative(s.median, ref.at("median"), "median");
  expectRelative(s.std, ref.at("std"), "std");
  expectRelative(s.min, ref.at("min"), "min");
  expectRelative(s.max, ref.at("max"), "max");
  expectRelative(s.sse, ref.at("sse"), "sse");
}

class EvoReferenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    io::TrajectoryReadOptions o;
    o.format = io::TrajectoryFormat::kKitti;
    auto gt = io::readTrajectory(dataPath("trajectories/KITTI_00_gt.txt"), o);
    auto est = io::readTrajectory(dataPath("trajectories/KITTI_00_ORB.txt"), o);
    ASSERT_TRUE(gt.ok()) << gt.error();
    ASSERT_TRUE(est.ok()) << est.error();
    gt_ = *gt;
    est_ = *est;
  }

  // Whether evo's settings file `name` (in evo_reference_results/) says every
  // phrase: the reference numbers are only for the run it describes.
  static ::testing::AssertionResult infoSays(const std::string& name,
                                             std::initializer_list<const char*> phrases) {
    const std::string info = slurp("trajectories/evo_reference_results/" + name);
    for (const char* phrase : phrases) {
      if (info.find(phrase) == std::string::npos) {
        return ::testing::AssertionFailure() << name << " does not say '" << phrase << "'";
      }
    }
    return ::testing::AssertionSuccess();
  }

  core::Trajectory gt_, est_;
};

TEST_F(EvoReferenceTest, ApeSe3UmeyamaTranslation) {
  ASSERT_TRUE(infoSays("orb_ape_info.json", {"translation part", "SE(3) Umeyama"}));
  EvaluationOptions o;
  o.alignment = AlignmentMode::kSE3;
  auto r = evaluate(gt_, est_, o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->matched.size(), 4541u);
  expectStats(r->ape.translation,
              flatJsonNumbers(slurp("trajectories/evo_reference_results/orb_ape_stats.json")));
  // The numbers quoted in MANIFEST.md, as a second check of the file parsing.
  EXPECT_NEAR(r->ape.translation.rmse, 1.303450, 1e-6);
}

TEST_F(EvoReferenceTest, RpeTenMetresConsecutiveNotAligned) {
  ASSERT_TRUE(
      infoSays("orb_rpe_info.json", {"delta = 10.0 (m) using consecutive pairs", "not aligned"}));
  EvaluationOptions o;
  o.alignment = AlignmentMode::kNone;
  o.rpe.delta = 10.0;
  o.rpe.unit = DeltaUnit::kMeters;
  auto r = evaluate(gt_, est_, o);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto ref = flatJsonNumbers(slurp("trajectories/evo_reference_results/orb_rpe_stats.json"));
  // evo's count is sse / rmse^2.
  EXPECT_EQ(
      r->rpe.pairs.size(),
      static_cast<std::size_t>(std::llround(ref.at("sse") / (ref.at("rmse") * ref.at("rmse")))));
  expectStats(r->rpe.translation, ref);
  EXPECT_NEAR(r->rpe.translation.rmse, 0.226261, 1e-6);
}

TEST_F(EvoReferenceTest, RpeIsUnchangedBySe3Alignment) {
  EvaluationOptions o;
  o.rpe.delta = 10.0;
  o.rpe.unit = DeltaUnit::kMeters;
  o.alignment = AlignmentMode::kNone;
  auto none = evaluate(gt_, est_, o);
  o.alignment = AlignmentMode::kSE3;
  auto se3 = evaluate(gt_, est_, o);
  ASSERT_TRUE(none.ok() && se3.ok());
  ASSERT_EQ(none->rpe.pairs.size(), se3->rpe.pairs.size());
  EXPECT_NEAR(none->rpe.translation.rmse, se3->rpe.translation.rmse, 1e-9);
}

TEST_F(EvoReferenceTest, KittiDriftIsPlausible) {
  // No reference numbers are stored for the devkit metric; a good stereo/mono SLAM
  // estimate on sequence 00 drifts around one percent. Bound it loosely.
  EvaluationOptions o;
  auto r = evaluate(gt_, est_, o);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_FALSE(r->drift.segments.empty());
  EXPECT_GT(r->drift.translation_percent, 0.2);
  EXPECT_LT(r->drift.translation_percent, 3.0);
  EXPECT_GT(r->drift.rotation_deg_per_100m, 0.0);
  EXPECT_LT(r->drift.rotation_deg_per_100m, 2.0);
}

}  // namespace
}  // namespace omnimapper::eval
