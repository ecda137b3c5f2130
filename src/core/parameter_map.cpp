#include "omnimapper/core/plugin/parameter_map.h"

#include <algorithm>
#include <sstream>

#include "omnimapper/core/base/suggest.h"

namespace omnimapper::core {

namespace {

std::string valueText(const ParameterValue& v) {
  std::ostringstream os;
  if (const auto* b = std::get_if<bool>(&v)) os << (*b ? "true" : "false");
  if (const auto* i = std::get_if<std::int64_t>(&v)) os << *i;
  if (const auto* d = std::get_if<double>(&v)) os << *d;
  if (const auto* s = std::get_if<std::string>(&v)) os << '"' << *s << '"';
  if (const auto* l = std::get_if<std::vector<double>>(&v)) {
    os << '[';
    for (std::size_t k = 0; k < l->size(); ++k) os << (k ? ", " : "") << (*l)[k];
    os << ']';
  }
  return os.str();
}

}  // namespace

std::string parameterTypeName(const ParameterValue& value) {
  switch (value.index()) {
    case 0:
      return "bool";
    case 1:
      return "int";
    case 2:
      return "double";
    case 3:
      return "string";
    default:
      return "list of doubles";
  }
}

void ParameterMap::setValue(const std::string& key, ParameterValue value, int line) {
  values_[key] = Entry{std::move(value), line};
}

const ParameterValue* ParameterMap::find(const std::string& key) const {
  auto it = values_.find(key);
  return it == values_.end() ? nullptr : &it->second.value;
}

std::vector<std::string> ParameterMap::keys() const {
  std::vector<std::string> out;
  out.reserve(values_.size());
  for (const auto& [k, e] : values_) out.push_back(k);
  return out;
}

std::string ParameterMap::describeKey(const std::string& key) const {
  std::string s = context_.empty() ? key : context_ + "." + key;
  auto it = values_.find(key);
  if (it != values_.end() && it->second.line > 0)
    s += " (line " + std::to_string(it->second.line) + ")";
  return s;
}

template <typename T>
Result<T> ParameterMap::get(const std::string& key, const char* expected) const {
  auto it = values_.find(key);
  if (it == values_.end()) return Status::Error(describeKey(key) + ": missing required parameter");
  const ParameterValue& v = it->second.value;
  if (const auto* x = std::get_if<T>(&v)) return *x;
  if constexpr (std::is_same_v<T, double>) {
    // YAML writes 1 for 1.0; an integer where a real is expected is not a mistake.
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  }
  return Status::Error(describeKey(key) + ": expected " + expected + ", got " +
                       parameterTypeName(v) + " " + valueText(v));
}

Result<bool> ParameterMap::getBool(const std::string& key) const {
  return get<bool>(key, "a bool");
}
Result<std::int64_t> ParameterMap::getInt(const std::string& key) const {
  return get<std::int64_t>(key, "an int");
}
Result<double> ParameterMap::getDouble(const std::string& key) const {
  return get<double>(key, "a double");
}
Result<std::string> ParameterMap::getString(const std::string& key) const {
  return get<std::string>(key, "a string");
}
Result<std::vector<double>> ParameterMap::getVector(const std::string& key) const {
  return get<std::vector<double>>(key, "a list of doubles");
}

Result<bool> ParameterMap::getBool(const std::string& key, bool fallback) const {
  return contains(key) ? getBool(key) : Result<bool>(fallback);
}
Result<std::int64_t> ParameterMap::getInt(const std::string& key, std::int64_t fallback) const {
  return contains(key) ? getInt(key) : Result<std::int64_t>(fallback);
}
Result<double> ParameterMap::getDouble(const std::string& key, double fallback) const {
  return contains(key) ? getDouble(key) : Result<double>(fallback);
}
Result<std::string> ParameterMap::getString(const std::string& key,
                                            const std::string& fallback) const {
  return contains(key) ? getString(key) : Result<std::string>(fallback);
}
Result<std::vector<double>> ParameterMap::getVector(const std::string& key,
                                                    const std::vector<double>& fallback) const {
  return contains(key) ? getVector(key) : Result<std::vector<double>>(fallback);
}

Status ParameterMap::checkKnownKeys(const std::vector<std::string>& known) const {
  for (const auto& [key, entry] : values_) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string msg = describeKey(key) + ": unknown parameter";
    if (const std::string best = closestMatch(key, known); !best.empty()) {
      msg += "; did you mean '" + best + "'?";
    }
    if (!known.empty()) {
      msg += " (known:";
      for (const auto& k : known) msg += " " + k;
      msg += ")";
    }
    return Status::Error(msg);
  }
  return Status::Ok();
}

}  // namespace omnimapper::core
