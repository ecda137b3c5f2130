// ParamRange: the admissible interval of a numeric option, and the one
// range check every options struct's validate() and the ParamSchema use, so
// that all range errors read alike. Numbers are printed %g-style.
//
// Plain value types and free functions; safe from any thread.
#pragma once

#include <initializer_list>
#include <limits>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

/// A number printed %g-style: "0", "0.25", "1e+06", "inf", "nan".
std::string formatNumber(double value);

/// The admissible interval of a numeric parameter, in the parameter's unit.
/// NaN is never inside.
struct ParamRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;

  static ParamRange any() { return {}; }
  static ParamRange atLeast(double lo) { return {lo, kInf, false, true}; }            ///< [lo, inf)
  static ParamRange above(double lo) { return {lo, kInf, true, true}; }               ///< (lo, inf)
  static ParamRange closed(double lo, double hi) { return {lo, hi, false, false}; }   ///< [lo, hi]
  static ParamRange openLow(double lo, double hi) { return {lo, hi, true, false}; }   ///< (lo, hi]
  static ParamRange openHigh(double lo, double hi) { return {lo, hi, false, true}; }  ///< [lo, hi)
  static ParamRange open(double lo, double hi) { return {lo, hi, true, true}; }       ///< (lo, hi)

  bool contains(double v) const;
  /// "[0, 1e+06]", "(0, inf)"; "any" for any() (both ends infinite and closed).
  std::string toString() const;

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

/// Ok when `range` holds `value`; otherwise the error
/// "<name> = <value> is out of range <range>[ <unit>]", e.g.
/// "backend.lag = 1 is out of range [2, 1e+07]".
Status checkRange(const std::string& name, double value, const ParamRange& range,
                  const std::string& unit = "");

/// The first error among `checks` (a validate()'s list of checkRange calls), or Ok.
Status firstError(std::initializer_list<Status> checks);

}  // namespace omnimapper::core
