// ParameterMap: the generic parameters of one plugin (or reader) instance, a
// flat map from key to a small set of value types. The YAML layer fills it;
// plugin factories read it through typed getters that return a Result whose
// error names the key path (context + key) and the source line when known.
//
//   ParameterMap p("plugins.gps");
//   p.set("sigma", 0.5, /*line=*/12);
//   auto sigma = p.getDouble("sigma", 1.0);     // default when missing
//   if (!sigma) return sigma.status();          // "plugins.gps.sigma (line 12): ..."
//   if (auto s = p.checkKnownKeys({"sigma", "topic"}); !s) return s;  // misspelt keys
//
// Conversions: an integer is accepted where a double is asked for (YAML
// writes "1" for 1.0); nothing else is converted (no string -> number, no
// number -> bool). Not thread-safe for writing; concurrent const reads are
// safe. Plain value type (copyable).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

using ParameterValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

/// "bool", "int", "double", "string" or "list of doubles".
std::string parameterTypeName(const ParameterValue& value);

class ParameterMap {
 public:
  /// `context` prefixes every key in error messages, e.g. "plugins.gps".
  explicit ParameterMap(std::string context = "") : context_(std::move(context)) {}

  /// Inserts or overwrites. `line` is the 1-based source line (0: unknown).
  void setValue(const std::string& key, ParameterValue value, int line = 0);
  // Typed overloads, so that literals pick the intended alternative (a plain
  // variant parameter would turn "text" into a bool and 1.5 into an int).
  void set(const std::string& key, bool v, int line = 0) { setValue(key, v, line); }
  void set(const std::string& key, int v, int line = 0) {
    setValue(key, static_cast<std::int64_t>(v), line);
  }
  void set(const std::string& key, std::int64_t v, int line = 0) { setValue(key, v, line); }
  void set(const std::string& key, double v, int line = 0) { setValue(key, v, line); }
  void set(const std::string& key, const char* v, int line = 0) {
    setValue(key, std::string(v), line);
  }
  void set(const std::string& key, std::string v, int line = 0) {
    setValue(key, std::move(v), line);
  }
  void set(const std::string& key, std::vector<double> v, int line = 0) {
    setValue(key, std::move(v), line);
  }

  bool contains(const std::string& key) const { return values_.count(key) > 0; }
  const ParameterValue* find(const std::string& key) const;
  std::vector<std::string> keys() const;  ///< sorted
  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  const std::string& context() const { return context_; }
  /// "context.key (line N)", the way errors name a key.
  std::string describeKey(const std::string& key) const;

  // Required getters: an error when the key is missing or has another type.
  Result<bool> getBool(const std::string& key) const;
  Result<std::int64_t> getInt(const std::string& key) const;
  Result<double> getDouble(const std::string& key) const;
  Result<std::string> getString(const std::string& key) const;
  Result<std::vector<double>> getVector(const std::string& key) const;

  // Optional getters: `fallback` when missing, an error for a wrong type.
  Result<bool> getBool(const std::string& key, bool fallback) const;
  Result<std::int64_t> getInt(const std::string& key, std::int64_t fallback) const;
  Result<double> getDouble(const std::string& key, double fallback) const;
  Result<std::string> getString(const std::string& key, const std::string& fallback) const;
  Result<std::vector<double>> getVector(const std::string& key,
                                        const std::vector<double>& fallback) const;

  /// Error naming the first key not in `known` (with the closest known key as
  /// a suggestion), so a misspelt parameter is never silently ignored.
  Status checkKnownKeys(const std::vector<std::string>& known) const;

 private:
  struct Entry {
    ParameterValue value;
    int line = 0;
  };
  template <typename T>
  Result<T> get(const std::string& key, const char* expected) const;

  std::string context_;
  std::map<std::string, Entry> values_;
};

}  // namespace omnimapper::core
