#include "omnimapper/core/graph/values.h"

#include "omnimapper/core/base/check.h"



namespace omnimapper::core {

const Variable& Values::at(Key key) const {
  auto it = values_.find(key);
  OMNIMAPPER_CHECK(it != values_.end(), "Values::at: no variable {}", key.toString());
  return it->second;
}

Variable& Values::at(Key key) {
  auto it = values_.find(key);
  OMNIMAPPER_CHECK(it != values_.end(), "Values::at: no variable {}", key.toString());
  return it->second;
}

std::vector<Key> Values::keys() const {
  std::vector<Key> keys;
  keys.reserve(values_.size());
  for (const auto& [k, v] : values_) keys.push_back(k);
  return keys;
}

}  // namespace omnimapper::core
