#include "yaml_map.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "suggest.h"

namespace omnimapper::io::detail {

using core::Result;
using core::Status;

namespace {

bool isIntText(const std::string& s) {
  std::size_t k = 0;
  if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
  if (k == s.size()) return false;
  for (; k < s.size(); ++k) {
    if (s[k] < '0' || s[k] > '9') return false;
  }
  return true;
}

std::optional<double> parseDoubleText(const std::string& s) {
  // YAML 1.2 core schema spellings of infinity and NaN.
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf" || s == "+.INF")
    return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return -std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (s.empty()) return std::nullopt;
  // strtod also accepts "inf", "nan" and hex floats; YAML does not, and a
  // plugin name such as "infrared" must stay a string.
  const char c = s[0];
  const bool starts_ok = (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+';
  if (!starts_ok) return std::nullopt;
  for (char ch : s) {
    if (ch == 'x' || ch == 'X' || ch == 'n' || ch == 'N' || ch == 'i' || ch == 'I')
      return std::nullopt;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return std::nullopt;
  return v;
}

}  // namespace

Scalar classifyScalar(const YAML::Node& node) {
  Scalar s;
  if (!node.IsDefined() || node.IsNull()) return s;
  s.text = node.Scalar();
  // yaml-cpp tags quoted scalars "!" (non-specific): always strings.
  if (node.Tag() == "!") {
    s.kind = Scalar::Kind::kString;
    return s;
  }
  const std::string& t = s.text;
  if (t == "true" || t == "True" || t == "TRUE" || t == "false" || t == "False" || t == "FALSE") {
    s.kind = Scalar::Kind::kBool;
    s.b = t[0] == 't' || t[0] == 'T';
    return s;
  }
  if (isIntText(t)) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (errno != ERANGE) {
      s.kind = Scalar::Kind::kInt;
      s.i = static_cast<std::int64_t>(v);
      s.d = static_cast<double>(v);
      return s;
    }
  }
  if (auto d = parseDoubleText(t)) {
    s.kind = Scalar::Kind::kDouble;
    s.d = *d;
    return s;
  }
  s.kind = Scalar::Kind::kString;
  return s;
}

std::string describeNode(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null (no value)";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  const Scalar s = classifyScalar(node);
  switch (s.kind) {
    case Scalar::Kind::kBool:
      return "the bool " + s.text;
    case Scalar::Kind::kInt:
    case Scalar::Kind::kDouble:
      return "the number " + s.text;
    default:
      return "the string '" + s.text + "'";
  }
}

std::string where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.is_null() || m.line < 0) return file + ": ";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

Result<YamlMap> YamlMap::make(const std::string& file, const YAML::Node& node, std::string path) {
  YamlMap map(file, node, std::move(path));
  if (!node.IsDefined() || node.IsNull()) return map;
  if (!node.IsMap()) {
    return map.error(node, "", "expected a map of keys, got " + describeNode(node));
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) return map.error(it->first, "", "keys must be plain names");
    const std::string key = it->first.Scalar();
    if (!seen.insert(key).second) return map.error(it->first, key, "duplicate key");
  }
  return map;
}

std::string YamlMap::keyPath(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "(top level)" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

int YamlMap::line() const {
  const YAML::Mark m = node_.Mark();
  return (m.is_null() || m.line < 0) ? 0 : m.line + 1;
}

Status YamlMap::error(const YAML::Node& at, const std::string& key, const std::string& what) const {
  return Status::Error(where(file_, at) + keyPath(key) + ": " + what);
}

std::optional<YAML::Node> YamlMap::find(const std::string& key) {
  known_.push_back(key);
  if (!node_.IsDefined() || !node_.IsMap()) return std::nullopt;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  }
  return std::nullopt;
}

Status YamlMap::require(const std::string& key) {
  if (find(key)) return Status::Ok();
  return error(node_, key, "missing required key");
}

Status YamlMap::getDouble(const std::string& key, double& out, const Range& range) {
  auto n = find(key);
  if (!n) return Status::Ok();
  const Scalar s = n->IsScalar() ? classifyScalar(*n) : Scalar{};
  if (!n->IsScalar() || (s.kind != Scalar::Kind::kInt && s.kind != Scalar::Kind::kDouble)) {
    return error(*n, key, "expected a number, got " + describeNode(*n));
  }
  if (!range.contains(s.d)) {
    return error(*n, key, "value " + s.text + " is out of range " + range.toString());
  }
  out = s.d;
  return Status::Ok();
}

Status YamlMap::getOptionalDouble(const std::string& key, std::optional<double>& out,
                                  const Range& range) {
  double v = 0.0;
  const bool present = find(key).has_value();
  known_.pop_back();  // getDouble records it again
  if (Status s = getDouble(key, v, range); !s) return s;
  if (present) out = v;
  return Status::Ok();
}

Status YamlMap::getInt(const std::string& key, int& out, std::int64_t lo, std::int64_t hi) {
  auto n = find(key);
  if (!n) return Status::Ok();
  const Scalar s = n->IsScalar() ? classifyScalar(*n) : Scalar{};
  if (!n->IsScalar() || s.kind != Scalar::Kind::kInt) {
    return error(*n, key, "expected an integer, got " + describeNode(*n));
  }
  if (s.i < lo || s.i > hi) {
    return error(*n, key,
                 "value " + s.text + " is out of range [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  }
  out = static_cast<int>(s.i);
  return Status::Ok();
}

Status YamlMap::getBool(const std::string& key, bool& out) {
  auto n = find(key);
  if (!n) return Status::Ok();
  const Scalar s = n->IsScalar() ? classifyScalar(*n) : Scalar{};
  if (!n->IsScalar() || s.kind != Scalar::Kind::kBool) {
    return error(*n, key, "expected true or false, got " + describeNode(*n));
  }
  out = s.b;
  return Status::Ok();
}

Status YamlMap::getString(const std::string& key, std::string& out) {
  auto n = find(key);
  if (!n) return Status::Ok();
  if (!n->IsScalar()) return error(*n, key, "expected a string, got " + describeNode(*n));
  out = n->Scalar();
  return Status::Ok();
}

Status YamlMap::getNonEmptyString(const std::string& key, std::string& out) {
  auto n = find(key);
  if (!n) return Status::Ok();
  if (Status s = getString(key, out); !s.ok()) return s;
  if (out.empty()) return error(*n, key, "must not be empty");
  return Status::Ok();
}

Status YamlMap::getRequiredString(const std::string& key, std::string& out) {
  if (Status s = require(key); !s.ok()) return s;
  return getNonEmptyString(key, out);
}

Status YamlMap::getChoice(const std::string& key, std::string& out,
                          const std::vector<std::string>& choices) {
  auto n = find(key);
  if (!n) return Status::Ok();
  if (!n->IsScalar()) {
    return error(*n, key, "expected one of " + joinNames(choices) + ", got " + describeNode(*n));
  }
  const std::string v = n->Scalar();
  for (const std::string& c : choices) {
    if (v == c) {
      out = v;
      return Status::Ok();
    }
  }
  return error(*n, key,
               "unknown value '" + v + "'" + didYouMean(v, choices) +
                   " (expected one of: " + joinNames(choices) + ")");
}

Status YamlMap::getDoubleList(const std::string& key, std::vector<double>& out,
                              const std::vector<std::size_t>& sizes) {
  auto n = find(key);
  if (!n) return Status::Ok();
  std::string expected = "a list of numbers";
  if (!sizes.empty()) {
    expected = "a list of ";
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      expected += (k == 0 ? "" : " or ") + std::to_string(sizes[k]);
    }
    expected += " numbers";
  }
  if (!n->IsSequence()) return error(*n, key, "expected " + expected + ", got " + describeNode(*n));
  std::vector<double> values;
  for (std::size_t k = 0; k < n->size(); ++k) {
    const YAML::Node item = (*n)[k];
    const Scalar s = item.IsScalar() ? classifyScalar(item) : Scalar{};
    if (!item.IsScalar() || (s.kind != Scalar::Kind::kInt && s.kind != Scalar::Kind::kDouble) ||
        !std::isfinite(s.d)) {
      return error(item, key + "[" + std::to_string(k) + "]",
                   "expected a finite number, got " + describeNode(item));
    }
    values.push_back(s.d);
  }
  bool size_ok = sizes.empty();
  for (std::size_t sz : sizes) size_ok = size_ok || values.size() == sz;
  if (!size_ok) {
    return error(*n, key,
                 "expected " + expected + ", got " + std::to_string(values.size()) + " numbers");
  }
  out = std::move(values);
  return Status::Ok();
}

Status YamlMap::getStringList(const std::string& key, std::vector<std::string>& out) {
  auto n = find(key);
  if (!n) return Status::Ok();
  if (n->IsScalar()) {
    out = {n->Scalar()};
    return Status::Ok();
  }
  if (!n->IsSequence()) {
    return error(*n, key, "expected a list of names, got " + describeNode(*n));
  }
  std::vector<std::string> values;
  for (std::size_t k = 0; k < n->size(); ++k) {
    const YAML::Node item = (*n)[k];
    if (!item.IsScalar()) {
      return error(item, key + "[" + std::to_string(k) + "]",
                   "expected a name, got " + describeNode(item));
    }
    values.push_back(item.Scalar());
  }
  out = std::move(values);
  return Status::Ok();
}

Result<std::optional<YamlMap>> YamlMap::getMap(const std::string& key) {
  auto n = find(key);
  if (!n) return std::optional<YamlMap>();
  if (!n->IsMap() && !n->IsNull()) {
    return error(*n, key, "expected a map of keys, got " + describeNode(*n));
  }
  auto m = make(file_, *n, keyPath(key));
  if (!m.ok()) return m.status();
  return std::optional<YamlMap>(std::move(m).value());
}

Status YamlMap::checkUnknown() const {
  if (!node_.IsDefined() || !node_.IsMap()) return Status::Ok();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    bool known = false;
    for (const std::string& k : known_) known = known || k == key;
    if (known) continue;
    std::vector<std::string> unique;
    for (const std::string& k : known_) {
      bool dup = false;
      for (const std::string& u : unique) dup = dup || u == k;
      if (!dup) unique.push_back(k);
    }
    return error(
        it->first, key,
        "unknown key" + didYouMean(key, unique) + " (known keys: " + joinNames(unique) + ")");
  }
  return Status::Ok();
}

}  // namespace omnimapper::io::detail
