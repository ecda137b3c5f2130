// OutputPlugin: consumes the optimised map (trajectory files, graph export,
// point-cloud map, TSDF mesh, occupancy grid, run report).
//
//   onUpdate(snapshot)  after each optimisation (each Mapper::commit that ran
//                       the backend); may be skipped by plugins that only
//                       write at the end. Should be quick: it runs on the
//                       commit thread. Heavy work belongs in onFinish or in
//                       a worker that keeps the snapshot (it is immutable).
//   onFinish(snapshot)  exactly once, after the final full optimisation in
//                       Mapper::finish(). Files are written here, atomically
//                       (io::AtomicFile), into the run's output folder.
//
// Both are called on the thread that calls commit()/finish(), never
// concurrently with each other for the same plugin. They may call the
// Mapper's any-thread methods but never commit()/finish() (deadlock). An error Status is logged
// and reported in the run summary; the mapper continues.
#pragma once

#include <string>

#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

class OutputPlugin {
 public:
  virtual ~OutputPlugin() = default;

  virtual std::string name() const = 0;
  /// True makes the Mapper compute pose marginal covariances for the
  /// snapshots this plugin receives (costly: one marginal per pose).
  virtual bool wantsCovariances() const { return false; }

  virtual Status onUpdate(const MapSnapshot& /*snapshot*/) { return Status::Ok(); }
  virtual Status onFinish(const MapSnapshot& snapshot) = 0;
};

}  // namespace omnimapper::core
