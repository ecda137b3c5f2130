// MapperContext: what a measurement or pose plugin may ask of the mapper --
// and nothing else. Plugins receive it in start() instead of the concrete
// Mapper, so they depend on this header only (no backend, no commit logic)
// and their unit tests can hand them a fake (tests/plugin_test_context.h)
// without linking Ceres.
//
// Implemented by core::Mapper (see mapper.h for the trajectory semantics).
//
// Lifetime and ownership: the context outlives the plugin's run: it is valid
// from start() until the plugin's stop() returns. The plugin keeps a plain
// reference or pointer (it never owns the context) and must not call it
// after stop().
//
// Threads:
//   - getSymbolAtTime, findSymbolAtTime, addFactor, addVariable,
//     allocateKey, estimate and attachSensorData are
//     thread-safe: a plugin's worker thread calls them directly, also while
//     the run loop calls process() and while the mapper commits. The mapper
//     never holds its lock while it runs plugin code, so they may also be
//     called from PosePlugin::relativePose().
//   - options() and sensorFrames() are configured before the run and then
//     read-only: safe to read from any thread.
//
// Errors: addFactor and attachSensorData return a Status (unknown keys, null
// data, a finished mapper); nothing throws.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/factor_metadata.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/mapper/mapper_options.h"
#include "omnimapper/core/mapper/sensor_frames.h"

namespace omnimapper::core {

class MapperContext {
 public:
  virtual ~MapperContext() = default;

  /// The mapper's options; plugins read `dimension` (2: Pose2, 3: Pose3).
  virtual const MapperOptions& options() const = 0;
  /// Sensor-to-base transforms T_base_sensor (read-only during the run).
  virtual const SensorFrames& sensorFrames() const = 0;

  /// The pose key X(n) of T_world_base at `t`, created on first request.
  virtual Key getSymbolAtTime(Timestamp t) = 0;
  /// The pose key at `t` (within the mapper's stamp tolerance) if some
  /// plugin already made one, without creating it: for plugins that observe
  /// only at another plugin's keyframes.
  virtual std::optional<Key> findSymbolAtTime(Timestamp t) const = 0;
  /// Queues a factor on keys made by getSymbolAtTime (or declared variables).
  /// Error for a null factor, unknown keys, mismatched key types, or after finish.
  virtual Status addFactor(FactorPtr factor, FactorMetadata metadata) = 0;
  /// Declares a non-pose variable (a landmark such as a Plane3) with its
  /// initial value; it enters the backend with the first committed factor
  /// that uses it. `time` puts it in the vertex cluster of that instance;
  /// `constant` holds it fixed. Error for a pose-symbol key ('x'), a key
  /// already declared or an invalid value.
  virtual Status addVariable(Key key, const Variable& initial,
                             std::optional<Timestamp> time = std::nullopt,
                             bool constant = false) = 0;
  /// A fresh key of `symbol` (0, 1, 2, ... per symbol, skipping keys already
  /// declared), for addVariable. Error for 'x'.
  virtual Result<Key> allocateKey(char symbol) = 0;
  /// The latest estimate of a variable (optimised, else its initial value);
  /// nullopt for an unknown key.
  virtual std::optional<Variable> estimate(Key key) const = 0;
  /// Keeps `data` (in the frame of `sensor`) with pose `pose` for the output
  /// plugins (MapSnapshot::attached). The mapper holds the shared_ptr until
  /// it is destroyed: attach keyframes, not every measurement. Error for a
  /// key not made by getSymbolAtTime, or null data.
  virtual Status attachSensorData(Key pose, const std::string& sensor,
                                  std::shared_ptr<const RawData> data) = 0;
};

}  // namespace omnimapper::core
