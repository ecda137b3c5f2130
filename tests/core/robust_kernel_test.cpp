// Tests of omnimapper/core/graph/robust_kernel.h: rho(s) of each kernel against the
// header's formulas, rho' and rho'' against numeric differentiation, the
// small-residual limit, parsing and rejection of bad text and scales.
#include "omnimapper/core/graph/robust_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace omnimapper::core {
namespace {

using Type = RobustKernel::Type;

RobustKernel make(Type type, double scale) {
  auto k = RobustKernel::create(type, scale);
  EXPECT_TRUE(k.ok()) << k.error();
  return k.ok() ? *k : RobustKernel();
}

// rho(s) written from the header's definitions.
double expectedRho(Type type, double a, double s) {
  switch (type) {
    case Type::kNone:
      return s;
    case Type::kHuber:
      return s <= a * a ? s : 2.0 * a * std::sqrt(s) - a * a;
    case Type::kCauchy:
      return a * a * std::log1p(s / (a * a));
    case Type::kGemanMcClure:
      return a * a * s / (a * a + s);
  }
  return 0.0;
}

const std::vector<double>& samples() {
  static const std::vector<double> s = {1e-8, 1e-3, 0.1,  0.5,  0.99, 1.5, 2.0,
                                        3.9,  4.1,  10.0, 50.0, 1e3,  1e5};
  return s;
}

TEST(RobustKernelTest, ValuesMatchDefinitions) {
  for (Type type : {Type::kNone, Type::kHuber, Type::kCauchy, Type::kGemanMcClure}) {
    for (double a : {0.5, 1.0, 2.0}) {
      const RobustKernel k = type == Type::kNone ? RobustKernel() : make(type, a);
      for (double s : samples()) {
        const double expected = expectedRho(type, a, s);
        EXPECT_NEAR(k.evaluate(s)[0], expected, 1e-12 * std::max(1.0, std::abs(expected)))
            << static_cast<int>(type) << " a=" << a << " s=" << s;
      }
      // Zero residual has zero cost and unit slope (rho(s) ~= s for small s).
      EXPECT_EQ(k.evaluate(0.0)[0], 0.0);
      EXPECT_NEAR(k.evaluate(0.0)[1], 1.0, 1e-15);
    }
  }
}

TEST(RobustKernelTest, DerivativesMatchNumeric) {
  for (Type type : {Type::kNone, Type::kHuber, Type::kCauchy, Type::kGemanMcClure}) {
    for (double a : {0.5, 1.0, 2.0}) {
      const RobustKernel k = type == Type::kNone ? RobustKernel() : make(type, a);
      for (double s : samples()) {
        if (s < 1e-6) continue;
        // Not across the Huber switch at s = a^2.
        if (type == Type::kHuber && std::abs(s - a * a) < 1e-3) continue;
        const double h = 1e-5 * std::max(1.0, s);
        const auto v = k.evaluate(s);
        const auto vp = k.evaluate(s + h);
        const auto vm = k.evaluate(s - h);
        const double d1 = (vp[0] - vm[0]) / (2.0 * h);
        const double d2 = (vp[1] - vm[1]) / (2.0 * h);
        EXPECT_NEAR(v[1], d1, 1e-7 * std::max(1.0, std::abs(d1)))
            << static_cast<int>(type) << " a=" << a << " s=" << s;
        EXPECT_NEAR(v[2], d2, 1e-6 * std::max(1.0, std::abs(d2)))
            << static_cast<int>(type) << " a=" << a << " s=" << s;
      }
    }
  }
}

TEST(RobustKernelTest, ClosedFormDerivatives) {
  const double a = 1.5;
  const RobustKernel huber = make(Type::kHuber, a);
  EXPECT_EQ(huber.evaluate(1.0)[1], 1.0);
  EXPECT_EQ(huber.evaluate(1.0)[2], 0.0);
  EXPECT_NEAR(huber.evaluate(9.0)[0], 2.0 * a * 3.0 - a * a, 1e-14);
  EXPECT_NEAR(huber.evaluate(9.0)[1], a / 3.0, 1e-15);
  EXPECT_NEAR(huber.evaluate(9.0)[2], -a / (2.0 * 27.0), 1e-15);
  // Huber is continuous with a continuous slope at s = a^2.
  EXPECT_NEAR(huber.evaluate(a * a * (1 + 1e-12))[0], a * a, 1e-10);
  EXPECT_NEAR(huber.evaluate(a * a * (1 + 1e-12))[1], 1.0, 1e-10);
  const RobustKernel cauchy = make(Type::kCauchy, a);
  EXPECT_NEAR(cauchy.evaluate(2.25)[1], 0.5, 1e-15);           // 1 / (1 + s/a^2)
  EXPECT_NEAR(cauchy.evaluate(2.25)[2], -0.25 / 2.25, 1e-15);  // -1 / (a^2 (1 + s/a^2)^2)
  const RobustKernel gm = make(Type::kGemanMcClure, a);
  EXPECT_NEAR(gm.evaluate(2.25)[1], 0.25, 1e-15);               // a^4 / (a^2 + s)^2
  EXPECT_NEAR(gm.evaluate(2.25)[2], -2.0 * 0.25 / 4.5, 1e-15);  // -2 a^4 / (a^2 + s)^3
  // Geman-McClure saturates at a^2, Cauchy grows without bound but slower than s.
  EXPECT_NEAR(gm.evaluate(1e12)[0], a * a, 1e-9);
  EXPECT_LT(cauchy.evaluate(1e6)[0], 1e6 * 1e-3);
  const RobustKernel none;
  EXPECT_TRUE(none.isNone());
  EXPECT_EQ(none.evaluate(7.0)[0], 7.0);
  EXPECT_EQ(none.evaluate(7.0)[1], 1.0);
  EXPECT_EQ(none.evaluate(7.0)[2], 0.0);
}

TEST(RobustKernelTest, Parse) {
  // The last two are defaults of the implementation: an empty text is no
  // kernel, a name without a scale has scale 1. (No scale is checked for none.)
  const struct {
    const char* text;
    Type type;
    double scale;
  } kCases[] = {
      {"huber:1.0", Type::kHuber, 1.0},
      {"cauchy:2", Type::kCauchy, 2.0},
      {"geman_mcclure:0.25", Type::kGemanMcClure, 0.25},
      {"none", Type::kNone, 0.0},
      {"", Type::kNone, 0.0},
      {"huber", Type::kHuber, 1.0},
  };
  for (const auto& c : kCases) {
    SCOPED_TRACE(std::string("'") + c.text + "'");
    const auto k = RobustKernel::parse(c.text);
    ASSERT_TRUE(k.ok()) << k.error();
    EXPECT_EQ(k->type(), c.type);
    EXPECT_EQ(k->isNone(), c.type == Type::kNone);
    if (c.type != Type::kNone) {
      EXPECT_EQ(k->scale(), c.scale);
    }
  }
}

TEST(RobustKernelTest, ToStringParsesBackExactly) {
  // Graph export writes toString(); reading it back must give the same kernel,
  // including scales that six fixed decimals would round (or round to zero).
  for (const RobustKernel& k : {RobustKernel(), make(Type::kHuber, 1.0), make(Type::kCauchy, 2.0),
                                make(Type::kGemanMcClure, 0.25), make(Type::kHuber, 1.345),
                                make(Type::kCauchy, 0.1), make(Type::kHuber, 1.23456789012345),
                                make(Type::kCauchy, 1e-7), make(Type::kGemanMcClure, 12345678.9)}) {
    const auto back = RobustKernel::parse(k.toString());
    ASSERT_TRUE(back.ok()) << k.toString() << ": " << back.error();
    EXPECT_EQ(back->type(), k.type()) << k.toString();
    if (!k.isNone()) {
      EXPECT_EQ(back->scale(), k.scale()) << k.toString();
    }
  }
}

TEST(RobustKernelTest, RejectsBadTextWithMessage) {
  for (const char* bad : {"huber:", ":1.0", "huber:abc", "huber:1.0x", "huber:1:2", "tukey:1.0",
                          "huber:0", "huber:-1", "cauchy:nan", "cauchy:inf", "huber 1.0"}) {
    const auto k = RobustKernel::parse(bad);
    EXPECT_FALSE(k.ok()) << '"' << bad << '"';
    EXPECT_FALSE(k.error().empty()) << '"' << bad << '"';
  }
  // An unknown name lists the known ones.
  const auto unknown = RobustKernel::parse("tukey:1.0");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("huber"), std::string::npos) << unknown.error();
}

TEST(RobustKernelTest, CreateRejectsBadScale) {
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    for (Type type : {Type::kHuber, Type::kCauchy, Type::kGemanMcClure}) {
      const auto k = RobustKernel::create(type, bad);
      EXPECT_FALSE(k.ok()) << bad;
      EXPECT_FALSE(k.error().empty());
    }
  }
  EXPECT_TRUE(RobustKernel::create(Type::kHuber, 1e-3).ok());
}

}  // namespace
}  // namespace omnimapper::core
