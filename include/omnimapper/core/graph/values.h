// Values: a set of variables indexed by Key (an estimate of the whole graph
// or of part of it). Not thread-safe; copy it to hand it to another thread.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core {

class Values {
 public:
  using Map = std::map<Key, Variable>;

  /// Inserts or overwrites.
  void insert(Key key, Variable value) { values_[key] = std::move(value); }
  void insertPose2(Key key, const Pose2& p) { insert(key, Variable::fromPose2(p)); }
  void insertPose3(Key key, const Pose3& p) { insert(key, Variable::fromPose3(p)); }
  bool contains(Key key) const { return values_.count(key) > 0; }
  bool erase(Key key) { return values_.erase(key) > 0; }
  /// CHECK-fails when the key is missing.
  const Variable& at(Key key) const;
  Variable& at(Key key);
  const Variable* find(Key key) const {
    auto it = values_.find(key);
    return it == values_.end() ? nullptr : &it->second;
  }
  Pose2 pose2(Key key) const { return at(key).pose2(); }
  Pose3 pose3(Key key) const { return at(key).pose3(); }

  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  std::vector<Key> keys() const;  ///< sorted
  Map::const_iterator begin() const { return values_.begin(); }
  Map::const_iterator end() const { return values_.end(); }

 private:
  Map values_;
};

}  // namespace omnimapper::core
