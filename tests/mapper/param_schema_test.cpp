// core::ParamSchema: one declaration gives the known-key check (with a
// did-you-mean), typed reading with defaults, range errors naming
// "context.key (line N)" with compact numbers, the range check of a struct
// made in code, and the Markdown docs table.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "omnimapper/core/plugin/param_schema.h"

namespace omnimapper::core {
namespace {

using ::testing::HasSubstr;

struct Inner {
  double gate = 0.5;
};

struct Options {
  enum class Mode { kFast, kExact };
  std::vector<std::string> sensors;
  double sigma = 1.0;
  double angle = 10.0 * M_PI / 180.0;
  int iterations = 40;
  bool loop = true;
  std::string label = "run";
  Mode mode = Mode::kFast;
  bool tum = true;
  bool kitti = false;
  Inner inner;
};

const ParamSchema<Options>& schema() {
  static const ParamSchema<Options> s =
      ParamSchema<Options>("demo")
          .names("sensors", &Options::sensors, "sensor ids")
          .real("sigma", &Options::sigma, ParamRange::openLow(0.0, 1e6), "m", "noise")
          .angleDeg("angle_deg", &Options::angle, ParamRange::closed(0.0, 180.0), "turn")
          .integer("iterations", &Options::iterations, 1, 1000, "iteration limit")
          .flag("loop", &Options::loop, "loops on")
          .text("label", &Options::label, "a label")
          .choice("mode", &Options::mode,
                  std::vector<std::pair<std::string, Options::Mode>>{
                      {"fast", Options::Mode::kFast}, {"exact", Options::Mode::kExact}},
                  "speed")
          .flagSet("formats", {{"tum", &Options::tum}, {"kitti", &Options::kitti}}, "files")
          .real("gate", [](Options& o) -> double& { return o.inner.gate; },
                ParamRange::atLeast(0.0), "m", "nested field");
  return s;
}

TEST(ParamSchemaTest, MissingKeysKeepTheDefaultsAndPresentKeysAreRead) {
  ParameterMap p("plugins.demo.params");
  auto defaults = schema().read(p);
  ASSERT_TRUE(defaults.ok()) << defaults.error();
  EXPECT_DOUBLE_EQ(defaults->sigma, 1.0);
  EXPECT_EQ(defaults->iterations, 40);

  p.set("sensors", "a, b");
  p.set("sigma", 2);  // an integer where a number is expected
  p.set("angle_deg", 90.0);
  p.set("iterations", 7);
  p.set("loop", false);
  p.set("label", "x");
  p.set("mode", "exact");
  p.set("formats", "kitti");
  p.set("gate", 0.25);
  auto o = schema().read(p);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_EQ(o->sensors, (std::vector<std::string>{"a", "b"}));
  EXPECT_DOUBLE_EQ(o->sigma, 2.0);
  EXPECT_NEAR(o->angle, M_PI / 2, 1e-15);  // degrees in, radians stored
  EXPECT_EQ(o->iterations, 7);
  EXPECT_FALSE(o->loop);
  EXPECT_EQ(o->label, "x");
  EXPECT_EQ(o->mode, Options::Mode::kExact);
  EXPECT_FALSE(o->tum);
  EXPECT_TRUE(o->kitti);
  EXPECT_DOUBLE_EQ(o->inner.gate, 0.25);
}

TEST(ParamSchemaTest, UnknownKeysSuggestTheClosestKnownOne) {
  ParameterMap p("plugins.demo.params");
  p.set("sigmma", 1.0, 4);
  const std::string e = schema().read(p).error();
  EXPECT_THAT(e, HasSubstr("plugins.demo.params.sigmma (line 4): unknown parameter"));
  EXPECT_THAT(e, HasSubstr("did you mean 'sigma'?"));
  EXPECT_EQ(schema().keys().front(), "sensors");
  EXPECT_EQ(schema().keys().size(), 9u);
}

TEST(ParamSchemaTest, RangeErrorsNameKeyLineValueRangeAndUnitCompactly) {
  auto error = [](const std::string& key, auto value) {
    ParameterMap p("plugins.demo.params");
    p.set(key, value, 12);
    auto o = schema().read(p);
    EXPECT_FALSE(o.ok()) << key;
    return o.ok() ? std::string() : o.error();
  };
  EXPECT_EQ(error("sigma", 0.0), "plugins.demo.params.sigma (line 12): 0 is out of range (0, 1e+06] m");
  // Never the 309 digits std::to_string prints for the largest double.
  EXPECT_EQ(error("sigma", std::numeric_limits<double>::max()),
            "plugins.demo.params.sigma (line 12): 1.79769e+308 is out of range (0, 1e+06] m");
  EXPECT_EQ(error("angle_deg", 181.0),
            "plugins.demo.params.angle_deg (line 12): 181 is out of range [0, 180] deg");
  EXPECT_EQ(error("iterations", 0),
            "plugins.demo.params.iterations (line 12): 0 is out of range [1, 1000]");
  EXPECT_THAT(error("gate", -0.5), HasSubstr("gate (line 12): -0.5 is out of range [0, inf) m"));
  EXPECT_THAT(error("gate", std::nan("")), HasSubstr("nan is out of range"));
  EXPECT_THAT(error("sigma", "wide"), HasSubstr("sigma (line 12): expected a double, got string"));
  EXPECT_THAT(error("iterations", 2.5), HasSubstr("iterations (line 12): expected an int"));
  EXPECT_EQ(error("mode", "exakt"),
            "plugins.demo.params.mode (line 12): unknown value 'exakt'; did you mean 'exact'? "
            "(expected fast, exact)");
  EXPECT_THAT(error("formats", "tum,g2o"), HasSubstr("formats (line 12): unknown format 'g2o'"));
  EXPECT_THAT(error("formats", " , "), HasSubstr("formats (line 12): no format given"));
}

TEST(ParamSchemaTest, CheckAppliesTheSameRangesToAStructMadeInCode) {
  Options o;
  EXPECT_TRUE(schema().check(o).ok());
  o.iterations = 5000;
  std::string key;
  const Status s = schema().check(o, &key);
  EXPECT_EQ(s.message(), "demo: iterations = 5000 is out of range [1, 1000]");
  EXPECT_EQ(key, "iterations");
  o.iterations = 3;
  o.angle = M_PI;  // 180 deg: inside the closed range
  EXPECT_TRUE(schema().check(o).ok());
  o.sigma = std::numeric_limits<double>::infinity();
  EXPECT_EQ(schema().check(o).message(), "demo: sigma = inf is out of range (0, 1e+06] m");
}

TEST(ParamSchemaTest, TableRowsCarryTypeDefaultUnitRangeAndDoc) {
  const ParamTable t = schema().table();
  ASSERT_EQ(t.rows.size(), 9u);
  const std::string md = t.markdown();
  EXPECT_EQ(md.rfind("| parameter | type | default | unit | range | description |\n|---|---|---|---|---|---|\n", 0), 0u);
  for (const char* row : {
           "| `sensors` | list of names |  |  |  | sensor ids |\n",
           "| `sigma` | number | `1` | m | `(0, 1e+06]` | noise |\n",
           "| `angle_deg` | number | `10` | deg | `[0, 180]` | turn |\n",
           "| `iterations` | integer | `40` |  | `[1, 1000]` | iteration limit |\n",
           "| `loop` | bool | `true` |  |  | loops on |\n",
           "| `mode` | string | `fast` |  | `one of: fast, exact` | speed |\n",
           "| `formats` | list of names | `tum` |  | `any of: tum, kitti` | files |\n",
           "| `gate` | number | `0.5` | m | `[0, inf)` | nested field |\n",
       }) {
    EXPECT_THAT(md, HasSubstr(row));
  }
  EXPECT_EQ(t.keys(), schema().keys());
}

TEST(ParamSchemaTest, RangesAndNumbers) {
  EXPECT_EQ(formatNumber(0.0), "0");
  EXPECT_EQ(formatNumber(0.196), "0.196");
  EXPECT_EQ(formatNumber(1e9), "1e+09");
  EXPECT_EQ(ParamRange::any().toString(), "any");
  EXPECT_EQ(ParamRange::open(0, 1).toString(), "(0, 1)");
  EXPECT_EQ(ParamRange::openHigh(-1, 0).toString(), "[-1, 0)");
  EXPECT_TRUE(ParamRange::closed(0, 1).contains(1.0));
  EXPECT_FALSE(ParamRange::openLow(0, 1).contains(0.0));
  EXPECT_FALSE(ParamRange::openHigh(0, 1).contains(1.0));
  EXPECT_FALSE(ParamRange::any().contains(std::nan("")));
  EXPECT_TRUE(ParamRange::any().contains(-std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace omnimapper::core
