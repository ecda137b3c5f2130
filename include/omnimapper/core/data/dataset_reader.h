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
// Implementing a reader: derive, implement sensors() and loadRaw(), and
// either
//   * index the dataset once when opened: fill a StreamIndex (stamp, sensor,
//     record of every element, in stream order), hand it to setStreamIndex()
//     and implement indexedElement() to add an element's location; the base
//     then walks the index for next() and next(sensor) and reports extent(); or
//   * stream lazily: override readNext() and readNext(sensor).
// The base class applies mode, window, laziness and budget, so the derived
// class only parses the format.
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
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/data/memory_budget.h"
#include "omnimapper/core/graph/factor_metadata.h"
#include "omnimapper/core/math/pose3.h"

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

/// What an indexed dataset holds, known before reading (the run loop's
/// progress bar; readers without it get a progress line without percentage).
struct DatasetExtent {
  std::size_t elements = 0;  ///< elements in the whole dataset (before any time window)
  TimeRange span;            ///< first and last stamp (dataset time); an instant at 0 when empty
};

/// The merged element stream of a dataset indexed when opened: one entry per
/// element, in stream order; the position of an entry is the element's id.
/// Built once by the reader, then read-only (safe to read concurrently).
class StreamIndex {
 public:
  struct Entry {
    Timestamp stamp;
    std::uint32_t sensor = 0;  ///< position in sensors()
    std::uint32_t record = 0;  ///< the reader's own number of the record within its sensor
  };

  StreamIndex() = default;
  /// Entries already in stream order (a reader with its own rule for equal
  /// stamps, e.g. file order). Every entry's sensor must be < sensors.size().
  StreamIndex(std::vector<std::string> sensors, std::vector<Entry> entries);
  /// Merges per-sensor stamp lists (stamps[s] holds sensor s's records in
  /// record order): by stamp; equal stamps by sensor position, then record.
  static StreamIndex merge(std::vector<std::string> sensors,
                           const std::vector<std::vector<Timestamp>>& stamps);

  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  const Entry& operator[](std::size_t position) const { return entries_[position]; }
  const std::vector<std::string>& sensors() const { return sensors_; }
  /// Position of `sensor` in sensors(), nullopt when unknown.
  std::optional<std::size_t> sensorPosition(const std::string& sensor) const;
  /// Stream positions of one sensor's entries, in stream order.
  const std::vector<std::size_t>& positionsOf(std::size_t sensor) const {
    return positions_[sensor];
  }
  /// True when the entries are in non-decreasing stamp order (then a window
  /// start is found by binary search).
  bool timeOrdered() const { return time_ordered_; }
  /// Count and first/last stamp of the stream.
  DatasetExtent extent() const;

 private:
  std::vector<std::string> sensors_;
  std::vector<Entry> entries_;
  std::vector<std::vector<std::size_t>> positions_;
  bool time_ordered_ = true;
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
  /// Element count and time span before reading, for readers that know them
  /// (default: the stream index's, nullopt without one).
  virtual std::optional<DatasetExtent> extent() const;
  /// The dataset's reference trajectory as poses T_world_camera (the
  /// dataset's own world frame, metres) at the element stamps, or nullopt
  /// when it has none (readers of datasets whose reference is not a file, or
  /// not stamped like the elements: 7-Scenes, ICL-NUIM). The runner writes it
  /// as OUT/ground_truth.tum and reports ATE against it.
  virtual std::optional<Trajectory> groundTruth() const { return std::nullopt; }
  /// Input the reader dropped under error_policy skip/reorder, by reason
  /// ("malformed", "odometry jump", ...) -> lines or records; the run
  /// summary prints them, so nothing is skipped silently. Default: none.
  virtual std::map<std::string, std::size_t> skippedInput() const { return {}; }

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
  /// Indexed readers: hands the stream to the base (once, when opened); the
  /// default readNext()s then walk it.
  void setStreamIndex(StreamIndex index);
  const StreamIndex& streamIndex() const { return index_; }
  /// Indexed readers: the element of `entry` with its location (and raw data
  /// when it comes for free). The base sets id, stamp and sensor afterwards.
  virtual Element indexedElement(const StreamIndex::Entry& entry) const;

  /// The next element in time order, with raw data when it comes for free
  /// (the base drops it in lazy mode) or without (the base calls loadRaw in
  /// eager mode). Default: the stream index's next entry; streaming readers
  /// override both.
  virtual Result<std::optional<Element>> readNext();
  virtual Result<std::optional<Element>> readNext(const std::string& sensor);
  /// Reads the raw data stored at `element.location`.
  virtual Result<std::shared_ptr<const RawData>> loadRaw(const Element& element) = 0;

 private:
  Result<std::optional<Element>> pull(const std::function<Result<std::optional<Element>>()>& read,
                                      bool& ended);
  Status prepareRaw(Element& element);
  Element elementAt(std::size_t position) const;
  /// Puts the cursors at the window start (once, before the first element).
  void placeCursors();

  ReaderOptions options_;
  std::shared_ptr<MemoryBudget> budget_;
  bool ended_ = false;
  std::set<std::string> ended_sensors_;
  StreamIndex index_;
  bool indexed_ = false;
  std::size_t cursor_ = 0;
  std::vector<std::size_t> sensor_cursors_;  ///< into index_.positionsOf(s)
  bool cursors_placed_ = false;
};

}  // namespace omnimapper::core
