#include "omnimapper/core/plugin/param_schema.h"

#include <cmath>
#include <cstdio>

#include "omnimapper/core/base/suggest.h"
#include "omnimapper/core/base/text_fields.h"

namespace omnimapper::core {

std::string ParamTable::markdown() const {
  // Cells are wrapped in backticks where they are literal config text.
  const auto code = [](const std::string& s) { return s.empty() ? std::string() : "`" + s + "`"; };
  std::string out =
      "| parameter | type | default | unit | range | description |\n"
      "|---|---|---|---|---|---|\n";
  for (const ParamDoc& d : rows) {
    out += "| " + code(d.key) + " | " + d.type + " | " + code(d.default_value) + " | " + d.unit +
           " | " + code(d.range) + " | " + d.description + " |\n";
  }
  return out;
}

std::vector<std::string> ParamTable::keys() const {
  std::vector<std::string> out;
  for (const ParamDoc& d : rows) out.push_back(d.key);
  return out;
}

std::string outOfRangeMessage(const ParameterMap& p, const std::string& key, double value,
                              const ParamRange& range, const std::string& unit) {
  return p.describeKey(key) + ": " + formatNumber(value) + " is out of range " + range.toString() +
         (unit.empty() ? "" : " " + unit);
}

namespace detail {

std::vector<std::string> splitNames(const std::string& text) { return core::splitList(text); }

std::string joinNames(const std::vector<std::string>& names, const std::string& separator) {
  return core::joinNames(names, separator.c_str());
}

std::string unknownWordMessage(const ParameterMap& p, const std::string& key,
                               const std::string& word, const std::vector<std::string>& expected,
                               const std::string& what) {
  std::string msg = p.describeKey(key) + ": unknown " + what + " '" + word + "'";
  if (const std::string best = closestMatch(word, expected); !best.empty()) {
    msg += "; did you mean '" + best + "'?";
  }
  return msg + " (expected " + joinNames(expected, ", ") + ")";
}

}  // namespace detail

}  // namespace omnimapper::core
