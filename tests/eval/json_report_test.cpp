// JSON reports: key order kept, a non-finite number refused with its key path,
// and eval::toJson failing rather than writing NaN as null.
#include "omnimapper/eval/json_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "omnimapper/eval/evaluation.h"
#include "synthetic.h"

namespace omnimapper::eval {
namespace {

TEST(JsonReportTest, KeepsInsertionOrderOnOneLine) {
  JsonDocument doc = JsonDocument::object();
  doc["zeta"] = 1;
  doc["alpha"] = 2.5;
  doc["mid"] = {{"b", true}, {"a", nullptr}};
  auto text = dumpJsonReport(doc);
  ASSERT_TRUE(text.ok()) << text.error();
  EXPECT_EQ(*text, R"({"zeta":1,"alpha":2.5,"mid":{"b":true,"a":null}})");
}

TEST(JsonReportTest, RefusesNanAndInfinityNamingTheKey) {
  JsonDocument doc = JsonDocument::object();
  doc["ok"] = 1.0;
  doc["stats"] = {{"rmse", std::numeric_limits<double>::quiet_NaN()}};
  auto nan = dumpJsonReport(doc);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().find("stats.rmse is nan"), std::string::npos) << nan.error();

  JsonDocument arr = JsonDocument::object();
  arr["rotation"] = JsonDocument::array(
      {JsonDocument::array({1.0, 0.0}), JsonDocument::array({0.0, -HUGE_VAL})});
  auto inf = dumpJsonReport(arr);
  ASSERT_FALSE(inf.ok());
  EXPECT_NE(inf.error().find("rotation[1][1] is -inf"), std::string::npos) << inf.error();
  EXPECT_FALSE(checkFiniteNumbers(arr).ok());
  arr["rotation"][1][1] = 1.0;
  EXPECT_TRUE(checkFiniteNumbers(arr).ok());
}

TEST(JsonReportTest, EvaluationJsonRefusesANonFiniteResult) {
  const core::Trajectory gt = testing::integerPath(20);
  EvaluationOptions o;
  o.alignment = AlignmentMode::kNone;
  auto r = evaluate(gt, gt, o);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_TRUE(toJson(*r, o).ok());
  r->ape.translation.rmse = std::numeric_limits<double>::infinity();
  auto json = toJson(*r, o);
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.error().find("ape.rmse is inf"), std::string::npos) << json.error();
}

}  // namespace
}  // namespace omnimapper::eval
