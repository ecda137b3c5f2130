// FrozenPoses: chunked, shared storage of the poses a bounded-history Mapper
// retired (see the header for why chunks).
#include "omnimapper/core/mapper/frozen_poses.h"

#include <algorithm>

#include "omnimapper/core/base/check.h"

namespace omnimapper::core {

FrozenPose::FrozenPose(Timestamp t, Key k, const Variable& estimate)
    : time(t), key(k), type(estimate.type()), data(Eigen::Matrix<double, 7, 1>::Zero()) {
  const int n = type.ambientDim();
  OMNIMAPPER_CHECK(type.isPose() && n <= 7, "FrozenPose: a {} is not a pose", type.name());
  for (int i = 0; i < n; ++i) data[i] = estimate.data()[i];
}

Variable FrozenPose::estimate() const { return Variable(type, data.head(type.ambientDim())); }

FrozenPoses::FrozenPoses(std::vector<std::shared_ptr<const Chunk>> chunks)
    : chunks_(std::move(chunks)) {
  for (const auto& c : chunks_) {
    size_ += c->poses.size();
    if (!c->poses.empty() && (!newest_ || c->last > *newest_)) newest_ = c->last;
  }
}

const FrozenPose* FrozenPoses::find(Key key) const {
  // Keys count pose creations, so a chunk's keys form a narrow range; the
  // front/back check skips the other chunks without a search.
  for (const auto& c : chunks_) {
    if (c->by_key.empty() || key < c->by_key.front().first || c->by_key.back().first < key)
      continue;
    auto it = std::lower_bound(c->by_key.begin(), c->by_key.end(), key,
                               [](const auto& e, Key k) { return e.first < k; });
    if (it != c->by_key.end() && it->first == key) return &c->poses[it->second];
  }
  return nullptr;
}

const FrozenPose* FrozenPoses::at(Timestamp t) const {
  for (const auto& c : chunks_) {
    if (c->poses.empty() || t < c->first || c->last < t) continue;
    auto it = std::lower_bound(c->poses.begin(), c->poses.end(), t,
                               [](const FrozenPose& p, Timestamp s) { return p.time < s; });
    if (it != c->poses.end() && it->time == t) return &*it;
  }
  return nullptr;
}

std::vector<const FrozenPose*> FrozenPoses::inTimeOrder() const {
  std::vector<const FrozenPose*> out;
  out.reserve(size_);
  bool sorted = true;
  for (const auto& c : chunks_) {
    if (!out.empty() && !c->poses.empty() && c->first < out.back()->time) sorted = false;
    for (const FrozenPose& p : c->poses) out.push_back(&p);
  }
  // Poses retire in commit order; only a pose spliced in late can retire
  // after a newer one, so this sort is rare.
  if (!sorted) {
    std::stable_sort(out.begin(), out.end(),
                     [](const FrozenPose* a, const FrozenPose* b) { return a->time < b->time; });
  }
  return out;
}

void FrozenPosesBuilder::add(FrozenPose pose) {
  if (!newest_ || pose.time > *newest_) newest_ = pose.time;
  tail_.push_back(std::move(pose));
  dirty_ = true;
  if (tail_.size() >= FrozenPoses::kChunkSize) {
    sealed_size_ += tail_.size();
    sealed_.push_back(seal(std::move(tail_)));
    tail_.clear();
  }
}

std::shared_ptr<const FrozenPoses::Chunk> FrozenPosesBuilder::seal(std::vector<FrozenPose> poses) {
  auto chunk = std::make_shared<FrozenPoses::Chunk>();
  std::stable_sort(poses.begin(), poses.end(),
                   [](const FrozenPose& a, const FrozenPose& b) { return a.time < b.time; });
  chunk->poses = std::move(poses);
  chunk->poses.shrink_to_fit();
  chunk->by_key.reserve(chunk->poses.size());
  for (std::size_t i = 0; i < chunk->poses.size(); ++i)
    chunk->by_key.emplace_back(chunk->poses[i].key, static_cast<std::uint32_t>(i));
  std::sort(chunk->by_key.begin(), chunk->by_key.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (!chunk->poses.empty()) {
    chunk->first = chunk->poses.front().time;
    chunk->last = chunk->poses.back().time;
  }
  return chunk;
}

std::shared_ptr<const FrozenPoses> FrozenPosesBuilder::publish() {
  if (!dirty_) return published_;
  std::vector<std::shared_ptr<const FrozenPoses::Chunk>> chunks = sealed_;
  if (!tail_.empty()) chunks.push_back(seal(tail_));
  published_ = std::make_shared<const FrozenPoses>(std::move(chunks));
  dirty_ = false;
  return published_;
}

}  // namespace omnimapper::core
