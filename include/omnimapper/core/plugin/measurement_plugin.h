// MeasurementPlugin: turns sensor data into factors (ICP, scan matching,
// planes, objects, GPS, ...).
//
// Life cycle (all calls from the run-loop thread, in this order):
//   start(context)     once, before the first element. The plugin keeps the
//                      MapperContext reference (it outlives the plugin's run)
//                      and may start its own worker thread here.
//   process(element)   for each element of a subscribed sensor, in time
//                      order. Must return quickly when a worker is used (hand
//                      the element over and return). When needsRawData() is
//                      true the run loop guarantees element.raw is loaded
//                      (DatasetReader::load in lazy mode); the plugin keeps
//                      the shared_ptr only as long as it needs the data, so
//                      the MemoryBudget can reclaim it.
//   flush()            blocks until every element already handed to
//                      process() has produced its factors (called before the
//                      final commit and when the run loop must drain).
//   stop()             stops and joins workers; afterwards the plugin must
//                      not call the context again. Idempotent.
//
// Producing factors: context.getSymbolAtTime(t) for the pose at each stamp the
// measurement refers to, then context.addFactor(factor, metadata). Both are
// thread-safe, so a worker thread calls them directly. Factors are expressed
// for the base frame (use context.sensorFrames()). See mapper_context.h for
// the whole contract.
//
// Errors: process() returns an error for data it cannot use (wrong raw type,
// corrupt payload); the run loop reports it and continues or stops as
// configured. No exceptions.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/mapper/mapper_context.h"

namespace omnimapper::core {

class MeasurementPlugin {
 public:
  virtual ~MeasurementPlugin() = default;

  /// Instance name from the config (unique in a run), used in metadata and logs.
  virtual std::string name() const = 0;
  /// Sensor ids whose elements this plugin receives.
  virtual std::vector<std::string> sensors() const = 0;

  /// False for plugins that use only stamps and metadata (raw data not loaded).
  virtual bool needsRawData() const { return true; }

  virtual Status start(MapperContext& context) = 0;
  virtual Status process(const Element& element) = 0;
  virtual void flush() {}
  virtual void stop() {}
};

/// The shape most measurement plugins share: a name, immutable options with
/// a `sensors` list (std::vector<std::string>), and the context kept by
/// start(). Plugins derive, add their state and implement process().
template <typename Options>
class MeasurementPluginBase : public MeasurementPlugin {
 public:
  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return options_.sensors; }
  /// Keeps `context`; a plugin that checks more overrides it and calls
  /// this (or startIn()).
  Status start(MapperContext& context) override {
    context_ = &context;
    return Status::Ok();
  }
  const Options& options() const { return options_; }

 protected:
  MeasurementPluginBase(std::string name, Options options)
      : name_(std::move(name)), options_(std::move(options)) {}
  /// start() for a plugin that works only in a `dimension`-D map; the error
  /// names the plugin as "<type> '<name>'".
  Status startIn(int dimension, const char* type, MapperContext& context) {
    if (context.options().dimension != dimension) {
      return Status::Error(std::string(type) + " '" + name_ + "': needs a " +
                           std::to_string(dimension) +
                           "D map (mapper.dimension: " + std::to_string(dimension) + ")");
    }
    return MeasurementPluginBase::start(context);
  }

  const std::string name_;
  const Options options_;
  MapperContext* context_ = nullptr;  ///< set by start()
};

}  // namespace omnimapper::core
