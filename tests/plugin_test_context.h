// FakeMapperContext: a core::MapperContext for plugin unit tests. It records
// what a plugin asks for and hands over -- poses per stamp, factors with
// their metadata, attached data -- and answers estimate() from values the
// test sets, so a plugin is tested without a Mapper, a backend or Ceres.
//
// Poses: getSymbolAtTime(t) returns X(n), n counting distinct stamps in
// order of first request (exact stamps; no tolerance). addFactor refuses a
// null factor and keys it did not hand out, like the Mapper.
// Thread-safe (one mutex), so plugins with worker threads can use it.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/mapper/mapper_context.h"

namespace omnimapper::test {

class FakeMapperContext : public core::MapperContext {
 public:
  struct AddedFactor {
    core::FactorPtr factor;
    core::FactorMetadata metadata;
  };
  struct Attached {
    core::Key pose;
    std::string sensor;
    std::shared_ptr<const core::RawData> data;
  };

  explicit FakeMapperContext(int dimension = 2) { options_.dimension = dimension; }

  /// Configuration before the plugin starts (as with the Mapper).
  core::SensorFrames& frames() { return frames_; }

  const core::MapperOptions& options() const override { return options_; }
  const core::SensorFrames& sensorFrames() const override { return frames_; }

  core::Key getSymbolAtTime(core::Timestamp t) override {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = poses_.find(t);
    if (it != poses_.end()) return it->second;
    const core::Key key = core::X(poses_.size());
    poses_.emplace(t, key);
    return key;
  }

  /// Exact stamps only (no tolerance), like getSymbolAtTime here.
  std::optional<core::Key> findSymbolAtTime(core::Timestamp t) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = poses_.find(t);
    if (it == poses_.end()) return std::nullopt;
    return it->second;
  }

  core::Status addFactor(core::FactorPtr factor, core::FactorMetadata metadata) override {
    if (!factor) return core::Status::Error("FakeMapperContext: null factor");
    std::lock_guard<std::mutex> lock(mutex_);
    for (core::Key k : factor->keys()) {
      if (!knownLocked(k)) {
        return core::Status::Error("FakeMapperContext: unknown key " + k.toString());
      }
    }
    factors_.push_back({std::move(factor), std::move(metadata)});
    return core::Status::Ok();
  }

  /// Records the variable (its initial value is what estimate() answers
  /// until the test calls setEstimate); refuses 'x' and duplicates like the Mapper.
  core::Status addVariable(core::Key key, const core::Variable& initial,
                           std::optional<core::Timestamp> /*time*/ = std::nullopt,
                           bool /*constant*/ = false) override {
    if (key.chr() == 'x') return core::Status::Error("FakeMapperContext: 'x' is for poses");
    if (!initial.isValid()) return core::Status::Error("FakeMapperContext: invalid variable");
    std::lock_guard<std::mutex> lock(mutex_);
    if (!variables_.emplace(key, initial).second) {
      return core::Status::Error("FakeMapperContext: " + key.toString() + " already declared");
    }
    estimates_.insert_or_assign(key, initial);
    return core::Status::Ok();
  }

  core::Result<core::Key> allocateKey(char symbol) override {
    if (symbol == 'x') return core::Status::Error("FakeMapperContext: 'x' is for poses");
    std::lock_guard<std::mutex> lock(mutex_);
    std::uint64_t& next = next_index_[symbol];
    while (variables_.count(core::Key(symbol, next)) > 0) ++next;
    return core::Key(symbol, next++);
  }

  std::optional<core::Variable> estimate(core::Key key) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = estimates_.find(key);
    if (it == estimates_.end()) return std::nullopt;
    return it->second;
  }

  core::Status attachSensorData(core::Key pose, const std::string& sensor,
                                std::shared_ptr<const core::RawData> data) override {
    if (!data) return core::Status::Error("FakeMapperContext: null data");
    std::lock_guard<std::mutex> lock(mutex_);
    if (!knownLocked(pose)) return core::Status::Error("FakeMapperContext: unknown pose");
    attached_.push_back({pose, sensor, std::move(data)});
    return core::Status::Ok();
  }

  // ---- inspection by the test ----------------------------------------------------
  void setEstimate(core::Key key, const core::Variable& value) {
    std::lock_guard<std::mutex> lock(mutex_);
    estimates_.insert_or_assign(key, value);
  }
  std::vector<AddedFactor> factors() const { return copyLocked(factors_); }
  std::map<core::Timestamp, core::Key> poses() const { return copyLocked(poses_); }
  std::vector<Attached> attached() const { return copyLocked(attached_); }
  /// Variables declared with addVariable (initial values).
  std::map<core::Key, core::Variable> variables() const { return copyLocked(variables_); }

 private:
  // A copy of `member` taken under mutex_ (plugins may add from their own threads).
  template <class T>
  T copyLocked(const T& member) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return member;
  }

  bool knownLocked(core::Key k) const {
    for (const auto& [t, key] : poses_) {
      if (key == k) return true;
    }
    return variables_.count(k) > 0;
  }

  core::MapperOptions options_;
  core::SensorFrames frames_;
  mutable std::mutex mutex_;
  std::map<core::Timestamp, core::Key> poses_;
  std::vector<AddedFactor> factors_;
  std::map<core::Key, core::Variable> estimates_;
  std::vector<Attached> attached_;
  std::map<core::Key, core::Variable> variables_;
  std::map<char, std::uint64_t> next_index_;
};

}  // namespace omnimapper::test
