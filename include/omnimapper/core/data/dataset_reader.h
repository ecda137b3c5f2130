// DatasetReader: the interface of every dataset format (TUM RGB-D, KAIST,
// PCD + poses, CARMEN, ...). It yields Elements in time order and can re-read
// an element's raw data from its location (ModuSLAM section III-B).
//
// Modes (ReaderOptions::mode):
//   stream       every element of the dataset, first to last;
//   time_window  only elements with start <= stamp <= end (dataset time).
// Raw data is read eagerly (ReaderOptions::load_raw) or left for load().
//
// Cursors: next() walks all sensors merged in time order; next(sensor) walks
// one sensor with its own cursor and does not move next()'s (ModuSLAM's
// per-sensor access). Both apply the mode's window.
//
// Memory: with a MemoryBudget attached, every raw payload handed out is
// charged to it. When the budget refuses, next() returns the element without
// raw data (its location still set, refusal counted and logged) and load()
// returns the error -- the budget is never exceeded silently.
//
// Errors: malformed input, missing files and unsorted timestamps are Result
// errors naming the file and line. Not thread-safe: one thread (the run loop)
// owns a reader; load() may be called by plugin workers only if the
// implementation says so.
//
// Implementing a reader: derive, implement sensors(), readNext(),
// readNext(sensor) and loadRaw(). The base class applies mode, window,
// laziness and budget, so the derived class only parses the format.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/data/memory_budget.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

enum class ReadMode { kStream, kTimeWindow };

std::string toString(ReadMode mode);
/// "stream" or "time_window".
Result<ReadMode> parseReadMode(const std::string& text);

struct ReaderOptions {
  ReadMode mode = ReadMode::kStream;
  /// Window bounds, dataset time, inclusive; used in kTimeWindow only.
  /// Requires start <= end.
  Timestamp start;
  Timestamp end;
  /// Read raw data with each element (true) or leave it for load() (false).
  bool load_raw = true;

  Status validate() const;
};

class DatasetReader {
 public:
  virtual ~DatasetReader() = default;

  /// Sensor ids this dataset provides, e.g. {"rgb", "depth", "imu"}.
  virtual std::vector<std::string> sensors() const = 0;

  /// Calibrated extrinsics the dataset ships (T_base_sensor per sensor id,
  /// e.g. KAIST's calibration/Vehicle2*.txt). The runner uses them for
  /// sensors the config gives no extrinsic. Default: none.
  virtual std::map<std::string, Pose3> sensorExtrinsics() const { return {}; }
  /// The dataset's reference trajectory file, in a format
  /// io::readTrajectory detects (TUM groundtruth.txt, a simulator's
  /// ground_truth.tum, ...), or nullopt when it has none. `omnimapper
  /// compare` evaluates against it.
  virtual std::optional<std::filesystem::path> groundTruthPath() const { return std::nullopt; }
  /// The dataset's reference trajectory as poses T_world_camera (the
  /// dataset's own world frame, metres) at the element stamps, or nullopt
  /// when it has none (readers of datasets whose reference is not a file, or
  /// not stamped like the elements: 7-Scenes, ICL-NUIM). The runner writes it
  /// as OUT/ground_truth.tum and reports ATE against it.
  virtual std::optional<Trajectory> groundTruth() const { return std::nullopt; }

  /// Applies mode and window; call before the first next(). Fails when the
  /// options do not validate.
  Status setOptions(const ReaderOptions& options);
  const ReaderOptions& options() const { return options_; }
  /// Attaches a budget (shared with the consumers that release data); null detaches.
  void setMemoryBudget(std::shared_ptr<MemoryBudget> budget) { budget_ = std::move(budget); }
  const std::shared_ptr<MemoryBudget>& memoryBudget() const { return budget_; }

  /// The next element of any sensor in time order; nullopt at the end of the
  /// data (or of the window). Error on malformed input.
  Result<std::optional<Element>> next();
  /// The next element of `sensor` (own cursor). Error for an unknown sensor.
  Result<std::optional<Element>> next(const std::string& sensor);
  /// Re-reads the raw data of `element` from its location (no-op when it
  /// already has raw data). Error when the location cannot be read or the
  /// budget refuses.
  Status load(Element& element);

 protected:
  /// Format parsing, implemented by each reader: the next element in time
  /// order, with raw data when it comes for free (the base drops it in lazy
  /// mode) or without (the base calls loadRaw in eager mode).
  virtual Result<std::optional<Element>> readNext() = 0;
  virtual Result<std::optional<Element>> readNext(const std::string& sensor) = 0;
  /// Reads the raw data stored at `element.location`.
  virtual Result<std::shared_ptr<const RawData>> loadRaw(const Element& element) = 0;

 private:
  Result<std::optional<Element>> pull(const std::function<Result<std::optional<Element>>()>& read,
                                      bool& ended);
  Status prepareRaw(Element& element);

  ReaderOptions options_;
  std::shared_ptr<MemoryBudget> budget_;
  bool ended_ = false;
  std::set<std::string> ended_sensors_;
};

}  // namespace omnimapper::core
