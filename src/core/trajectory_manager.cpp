#include "trajectory_manager.h"

#include <cstdlib>

namespace omnimapper::core::detail {

namespace {
// |a - b| without overflow for any two int64 stamps.
std::uint64_t distance(Timestamp a, Timestamp b) {
  const auto x = static_cast<std::uint64_t>(a.nanoseconds());
  const auto y = static_cast<std::uint64_t>(b.nanoseconds());
  return a < b ? y - x : x - y;
}
}  // namespace

std::optional<Key> TrajectoryManager::find(Timestamp t) const {
  if (auto it = poses_.find(t); it != poses_.end()) return it->second.key;
  if (tolerance_ns_ == 0) return std::nullopt;
  const auto* n = nearest(t);
  if (n == nullptr || distance(n->first, t) > static_cast<std::uint64_t>(tolerance_ns_)) {
    return std::nullopt;
  }
  return n->second.key;
}

const std::pair<const Timestamp, PoseRecord>* TrajectoryManager::nearest(Timestamp t) const {
  if (poses_.empty()) return nullptr;
  auto after = poses_.lower_bound(t);
  if (after == poses_.begin()) return &*after;
  auto before = std::prev(after);
  if (after == poses_.end()) return &*before;
  return distance(before->first, t) <= distance(after->first, t) ? &*before : &*after;
}

Key TrajectoryManager::create(Timestamp t, Variable initial) {
  const Key key = X(created_++);
  poses_.emplace(t, PoseRecord{key, std::move(initial), false});
  time_of_.emplace(key, t);
  uncommitted_.insert(t);
  observe(t);
  return key;
}

bool TrajectoryManager::erase(Key key) {
  auto it = time_of_.find(key);
  if (it == time_of_.end()) return false;
  uncommitted_.erase(it->second);
  poses_.erase(it->second);
  time_of_.erase(it);
  return true;
}

std::optional<Timestamp> TrajectoryManager::timeOf(Key key) const {
  auto it = time_of_.find(key);
  if (it == time_of_.end()) return std::nullopt;
  return it->second;
}

const PoseRecord* TrajectoryManager::recordOf(Key key) const {
  auto it = time_of_.find(key);
  return it == time_of_.end() ? nullptr : &poses_.at(it->second);
}

bool TrajectoryManager::isCommitted(Key key) const {
  auto it = time_of_.find(key);
  return it != time_of_.end() && poses_.at(it->second).committed;
}

void TrajectoryManager::markCommitted(Key key) {
  auto it = time_of_.find(key);
  if (it == time_of_.end()) return;
  poses_.at(it->second).committed = true;
  uncommitted_.erase(it->second);
}

std::vector<std::pair<Timestamp, PoseRecord>> TrajectoryManager::uncommittedUpTo(
    Timestamp cutoff) const {
  std::vector<std::pair<Timestamp, PoseRecord>> out;
  for (Timestamp t : uncommitted_) {
    if (t > cutoff) break;
    out.emplace_back(t, poses_.at(t));
  }
  return out;
}

void TrajectoryManager::observe(Timestamp t) {
  if (!latest_ || t > *latest_) latest_ = t;
}

}  // namespace omnimapper::core::detail
