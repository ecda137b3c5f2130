// FrozenPoses: the poses a Mapper with bounded history (MapperOptions::history)
// has retired. A fixed-lag backend marginalises a pose once it is older than
// the lag, and from then on its estimate never changes; the Mapper keeps
// only its stamp, key and that final estimate, and drops the pose from its
// graph, trajectory table and snapshots' live parts.
//
// Storage is a list of immutable chunks of kChunkSize poses each, shared by
// every snapshot that contains them: publishing a snapshot copies one pointer
// per chunk (and at most one chunk of not-yet-sealed poses), not the poses,
// so the cost of a commit does not grow with the length of the run. A pose
// costs about 80 bytes (stamp, key, up to 7 values, type), with no heap
// allocation of its own.
//
// A FrozenPoses object is immutable once built (FrozenPosesBuilder::publish)
// and safe to read from any thread.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core {

/// One retired pose: T_world_base at `time`, as the backend last estimated it.
struct FrozenPose {
  Timestamp time;
  Key key;
  VariableType type;                 ///< Pose2 or Pose3
  Eigen::Matrix<double, 7, 1> data;  ///< the variable's values; the first type.ambientDim() are used

  FrozenPose() = default;
  FrozenPose(Timestamp t, Key k, const Variable& estimate);
  Variable estimate() const;
};

class FrozenPoses {
 public:
  static constexpr std::size_t kChunkSize = 256;

  /// Poses of one chunk, sorted by time, and a key index into them.
  struct Chunk {
    std::vector<FrozenPose> poses;                          ///< sorted by time
    std::vector<std::pair<Key, std::uint32_t>> by_key;      ///< sorted by key
    Timestamp first, last;                                  ///< time span
  };

  FrozenPoses() = default;
  explicit FrozenPoses(std::vector<std::shared_ptr<const Chunk>> chunks);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// The newest stamp of any frozen pose; nullopt when empty.
  std::optional<Timestamp> newestTime() const { return newest_; }

  /// The frozen pose with this key; null when it is not frozen.
  /// O(chunks) range checks plus a binary search in the matching chunks.
  const FrozenPose* find(Key key) const;
  /// The frozen pose at exactly `t`; null when none.
  const FrozenPose* at(Timestamp t) const;
  /// Every frozen pose, in time order (chunks are merged when a late,
  /// spliced pose made two chunks overlap in time).
  std::vector<const FrozenPose*> inTimeOrder() const;

  const std::vector<std::shared_ptr<const Chunk>>& chunks() const { return chunks_; }

 private:
  std::vector<std::shared_ptr<const Chunk>> chunks_;
  std::size_t size_ = 0;
  std::optional<Timestamp> newest_;
};

/// The Mapper's side: appends poses as they retire and publishes immutable
/// FrozenPoses views of them. Not thread-safe (the commit thread owns it).
class FrozenPosesBuilder {
 public:
  void add(FrozenPose pose);
  std::size_t size() const { return sealed_size_ + tail_.size(); }
  /// The newest retired stamp; nullopt before the first.
  std::optional<Timestamp> newestTime() const { return newest_; }
  /// A view of everything added so far. Reuses the previous view when nothing
  /// was added since; otherwise O(chunks + kChunkSize).
  std::shared_ptr<const FrozenPoses> publish();

 private:
  static std::shared_ptr<const FrozenPoses::Chunk> seal(std::vector<FrozenPose> poses);

  std::vector<std::shared_ptr<const FrozenPoses::Chunk>> sealed_;
  std::size_t sealed_size_ = 0;
  std::vector<FrozenPose> tail_;
  std::optional<Timestamp> newest_;
  std::shared_ptr<const FrozenPoses> published_ = std::make_shared<const FrozenPoses>();
  bool dirty_ = false;
};

}  // namespace omnimapper::core
