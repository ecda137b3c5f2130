#include "omnimapper/eval/json_report.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

namespace omnimapper::eval {

namespace {

// Depth-first, in document order, so the first offending key is the one a
// reader of the report would meet first.
core::Status checkNode(const JsonDocument& node, const std::string& path) {
  if (node.is_number_float()) {
    const double v = node.get<double>();
    if (!std::isfinite(v)) {
      std::ostringstream os;
      os << "JSON report: " << (path.empty() ? std::string("the value") : path) << " is " << v
         << "; a JSON number must be finite";
      return core::Status::Error(os.str());
    }
    return core::Status::Ok();
  }
  if (node.is_object()) {
    for (const auto& [key, value] : node.items()) {
      if (core::Status s = checkNode(value, path.empty() ? key : path + "." + key); !s) return s;
    }
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (core::Status s = checkNode(node[i], path + "[" + std::to_string(i) + "]"); !s) return s;
    }
  }
  return core::Status::Ok();
}

}  // namespace

core::Status checkFiniteNumbers(const JsonDocument& doc) { return checkNode(doc, ""); }

core::Result<std::string> dumpJsonReport(const JsonDocument& doc) {
  if (core::Status s = checkFiniteNumbers(doc); !s) return s;
  return doc.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace omnimapper::eval
