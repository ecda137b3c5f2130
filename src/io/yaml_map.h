// YamlMap: typed, checked reading of one YAML mapping for the config parser
// (private to src/io). Every getter leaves the output untouched when the key
// is absent (so the struct's default stands), checks the type and range when
// present, and records the key as known; checkUnknown() then reports any key
// of the mapping that no getter asked for, with a "did you mean" suggestion.
// Errors read "<file>:<line>:<column>: <key path>: <what>".
//
// yaml-cpp throws; nothing here does (conversions are done by hand on the
// scalar text), so the config API stays exception-free.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "omnimapper/core/base/param_range.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::io::detail {

/// A numeric interval for range checks, printed "[0, 1e+06]" / "(0, inf)":
/// the core's ParamRange, so config and plugin parameters check alike.
using Range = core::ParamRange;

/// A scalar's text classified the YAML 1.2 core-schema way (quoted text is
/// always a string; yes/no/on/off are strings, not booleans).
struct Scalar {
  enum class Kind { kNull, kBool, kInt, kDouble, kString };
  Kind kind = Kind::kNull;
  bool b = false;
  std::int64_t i = 0;
  double d = 0.0;
  std::string text;
};
Scalar classifyScalar(const YAML::Node& node);
/// "a map", "a list", "null", "the string 'abc'", "the number 3", "the bool true".
std::string describeNode(const YAML::Node& node);

/// "<file>:<line>:<column>: " for a node (1-based; "<file>: " when unknown).
std::string where(const std::string& file, const YAML::Node& node);

class YamlMap {
 public:
  /// Error when `node` is neither a map nor null (null reads as empty) or
  /// has a duplicate key.
  static core::Result<YamlMap> make(const std::string& file, const YAML::Node& node,
                                    std::string path);

  const std::string& path() const { return path_; }
  std::string keyPath(const std::string& key) const;
  const YAML::Node& node() const { return node_; }
  int line() const;

  /// Marks `key` known; the value node when present.
  std::optional<YAML::Node> find(const std::string& key);
  /// Error "missing required key" when absent (marks it known).
  core::Status require(const std::string& key);

  core::Status getDouble(const std::string& key, double& out, const Range& range);
  core::Status getOptionalDouble(const std::string& key, std::optional<double>& out,
                                 const Range& range);
  core::Status getInt(const std::string& key, int& out, std::int64_t lo, std::int64_t hi);
  core::Status getBool(const std::string& key, bool& out);
  core::Status getString(const std::string& key, std::string& out);
  /// getString() for a value that, when given, must not be empty.
  core::Status getNonEmptyString(const std::string& key, std::string& out);
  /// A string that must be given and must not be empty (names, types, ids).
  core::Status getRequiredString(const std::string& key, std::string& out);
  /// A string that must be one of `choices` (suggestion on a typo).
  core::Status getChoice(const std::string& key, std::string& out,
                         const std::vector<std::string>& choices);
  /// A list of numbers whose length is one of `sizes` (any length when empty).
  core::Status getDoubleList(const std::string& key, std::vector<double>& out,
                             const std::vector<std::size_t>& sizes);
  /// A list of strings, or one string (a one-element list).
  core::Status getStringList(const std::string& key, std::vector<std::string>& out);
  /// A nested map; nullopt when absent.
  core::Result<std::optional<YamlMap>> getMap(const std::string& key);

  /// Error for the first key no getter asked for.
  core::Status checkUnknown() const;

  /// An error located at `at`, about `key` (may be empty: the map itself).
  core::Status error(const YAML::Node& at, const std::string& key, const std::string& what) const;

 private:
  YamlMap(std::string file, YAML::Node node, std::string path)
      : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)) {}

  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> known_;  // in the order asked (suggestions)
};

}  // namespace omnimapper::io::detail
