#include "omnimapper/core/graph/robust_kernel.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace omnimapper::core {

Result<RobustKernel> RobustKernel::create(Type type, double scale) {
  if (type == Type::kNone) return RobustKernel();
  if (!std::isfinite(scale) || scale <= 0.0) {
    return Status::Error("robust kernel scale must be finite and > 0, got " + std::to_string(scale));
  }
  return RobustKernel(type, scale);
}

Result<RobustKernel> RobustKernel::parse(const std::string& text) {
  if (text.empty() || text == "none") return RobustKernel();
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  double scale = 1.0;
  if (colon != std::string::npos) {
    const std::string number = text.substr(colon + 1);
    char* end = nullptr;
    scale = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size()) {
      return Status::Error("robust kernel '" + text + "': expected NAME:SCALE with a number, e.g. huber:1.0");
    }
  }
  Type type;
  if (name == "huber") {
    type = Type::kHuber;
  } else if (name == "cauchy") {
    type = Type::kCauchy;
  } else if (name == "geman_mcclure" || name == "gm") {
    type = Type::kGemanMcClure;
  } else {
    return Status::Error("unknown robust kernel '" + name +
                         "'; known: none, huber, cauchy, geman_mcclure");
  }
  return create(type, scale);
}

std::array<double, 3> RobustKernel::evaluate(double s) const {
  const double a2 = scale_ * scale_;
  switch (type_) {
    case Type::kNone:
      return {s, 1.0, 0.0};
    case Type::kHuber: {
      if (s <= a2) return {s, 1.0, 0.0};
      const double r = std::sqrt(s);
      return {2.0 * scale_ * r - a2, scale_ / r, -0.5 * scale_ / (s * r)};
    }
    case Type::kCauchy: {
      const double inv = 1.0 / (1.0 + s / a2);
      return {a2 * std::log1p(s / a2), inv, -inv * inv / a2};
    }
    case Type::kGemanMcClure: {
      const double d = a2 + s;
      return {a2 * s / d, a2 * a2 / (d * d), -2.0 * a2 * a2 / (d * d * d)};
    }
  }
  return {s, 1.0, 0.0};
}

namespace {

// Shortest text that parses back to exactly `v` ("1.345", "1e-07"), so that
// parse(toString()) is the same kernel; std::to_string's six fixed decimals
// would round 1.2345678 and turn 1e-7 into the invalid scale 0.
std::string shortestDouble(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

}  // namespace

std::string RobustKernel::toString() const {
  switch (type_) {
    case Type::kNone: return "none";
    case Type::kHuber: return "huber:" + shortestDouble(scale_);
    case Type::kCauchy: return "cauchy:" + shortestDouble(scale_);
    case Type::kGemanMcClure: return "geman_mcclure:" + shortestDouble(scale_);
  }
  return "none";
}

}  // namespace omnimapper::core
