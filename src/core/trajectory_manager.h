// TrajectoryManager: the Mapper's table of pose variables, one per stamp,
// with the time <-> key maps, the commit flags and the newest stamp seen.
// Private to src/core.
//
// Not synchronised: every call happens under the Mapper's state mutex.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core::detail {

struct PoseRecord {
  Key key;
  Variable initial;  ///< value at creation (the backend holds the estimate once committed)
  bool committed = false;
};

class TrajectoryManager {
 public:
  explicit TrajectoryManager(std::int64_t tolerance_ns) : tolerance_ns_(tolerance_ns) {}

  /// The pose at t: exact, else the nearest within the tolerance. O(log n).
  std::optional<Key> find(Timestamp t) const;
  /// The pose nearest to t (ties: the earlier one); null when empty. O(log n).
  const std::pair<const Timestamp, PoseRecord>* nearest(Timestamp t) const;
  /// Creates the pose at t (t must not exist) with key X(n), n = creation count.
  Key create(Timestamp t, Variable initial);
  /// Forgets a pose (retired or dropped by a bounded-history Mapper). Its key
  /// is never reused. False when unknown.
  bool erase(Key key);
  /// Poses created so far, erased ones included (the next key's index).
  std::uint64_t created() const { return created_; }

  std::optional<Timestamp> timeOf(Key key) const;
  /// Null for unknown keys.
  const PoseRecord* recordOf(Key key) const;
  bool isPose(Key key) const { return time_of_.count(key) > 0; }
  bool isCommitted(Key key) const;
  void markCommitted(Key key);

  /// Uncommitted poses with stamp <= cutoff, in time order.
  std::vector<std::pair<Timestamp, PoseRecord>> uncommittedUpTo(Timestamp cutoff) const;
  std::size_t numUncommitted() const { return uncommitted_.size(); }
  std::size_t size() const { return poses_.size(); }

  void observe(Timestamp t);
  /// The newest stamp seen; nullopt before the first.
  std::optional<Timestamp> latest() const { return latest_; }

 private:
  std::int64_t tolerance_ns_;
  std::map<Timestamp, PoseRecord> poses_;
  std::unordered_map<Key, Timestamp> time_of_;
  std::set<Timestamp> uncommitted_;
  std::optional<Timestamp> latest_;
  std::uint64_t created_ = 0;
};

}  // namespace omnimapper::core::detail
