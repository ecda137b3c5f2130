// The element a CSV-like reader (csv_log, carmen, kaist) hands to a plugin: a
// io::NumericRecord of named columns on one sensor, for the plugin tests that
// feed records by hand. Tests including this link omnimapper::io.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/io/numeric_record.h"

namespace omnimapper::testing {

/// Element `id` of `sensor` at `t_s` seconds carrying the columns `names` = `values`.
inline core::Element numericElement(core::ElementId id, double t_s, const std::string& sensor,
                                    const std::vector<std::string>& names,
                                    const std::vector<double>& values) {
  core::Element e;
  e.id = id;
  e.stamp = core::Timestamp::fromSeconds(t_s);
  e.sensor = sensor;
  e.raw = std::make_shared<io::NumericRecord>(
      std::make_shared<const std::vector<std::string>>(names), values);
  return e;
}

}  // namespace omnimapper::testing
