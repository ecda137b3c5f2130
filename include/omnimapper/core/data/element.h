// Element: one measurement of a dataset (ModuSLAM section III-B) -- a
// timestamp, the sensor it came from, where it lives in the dataset, and
// optionally its raw data. Raw data can be dropped once its factors exist
// (release()) and re-read on demand from the location (DatasetReader::load).
//
// Ownership: raw data is immutable and shared (std::shared_ptr<const RawData>);
// copies of an Element share it, and the memory is freed when the last copy
// releases it. Element itself is a plain value type; not thread-safe to
// mutate, safe to read concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

/// Unique within one run; readers number elements in reading order from 0.
using ElementId = std::uint64_t;

/// Base class of every raw measurement (a scan, an image, an IMU sample...).
/// Implementations report their heap footprint so a MemoryBudget can track it.
class RawData {
 public:
  virtual ~RawData() = default;
  /// Approximate bytes held by this object (payload plus containers). Must be
  /// cheap and constant for the object's lifetime.
  virtual std::size_t byteSize() const = 0;
};

/// Where an element's raw data lives, so a reader can re-read it. Fields a
/// format does not use stay at kUnset; `path` may be empty for readers that
/// keep a single open file.
struct ElementLocation {
  static constexpr std::uint64_t kUnset = std::numeric_limits<std::uint64_t>::max();
  std::string path;                    ///< file holding the data (absolute or reader-relative)
  std::uint64_t byte_offset = kUnset;  ///< offset of the record inside `path`
  std::uint64_t line = kUnset;         ///< 1-based line of the record in a text file
  std::uint64_t index = kUnset;        ///< index of the record in its file or sequence

  /// "path:line" / "path@offset" / "path#index" for error messages.
  std::string toString() const;
};

struct Element {
  ElementId id = 0;
  Timestamp stamp;     ///< acquisition time (ns), in the dataset's clock
  std::string sensor;  ///< sensor id as configured, e.g. "lidar_front"
  ElementLocation location;
  std::shared_ptr<const RawData> raw;  ///< null when not loaded or released

  bool hasRaw() const { return raw != nullptr; }
  /// Bytes of the loaded raw data, 0 when none.
  std::size_t rawBytes() const { return raw ? raw->byteSize() : 0; }
  /// The raw data as a concrete type, or null when absent or of another type.
  template <typename T>
  std::shared_ptr<const T> rawAs() const {
    return std::dynamic_pointer_cast<const T>(raw);
  }
  /// Drops this copy's reference to the raw data (use MemoryBudget::release
  /// to also update the budget).
  void release() { raw.reset(); }
};

}  // namespace omnimapper::core
