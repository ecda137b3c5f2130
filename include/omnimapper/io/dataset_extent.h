// DatasetExtent: an optional capability of a DatasetReader that knows, before
// reading, how many elements it holds and which time span they cover (readers
// that index their files up front). The run loop uses it for its progress
// bar: `dynamic_cast<const io::DatasetExtent*>(&reader)`; readers without it
// get a progress line without a percentage.
#pragma once

#include <cstddef>

#include "omnimapper/core/graph/factor_metadata.h"

namespace omnimapper::io {

class DatasetExtent {
 public:
  virtual ~DatasetExtent() = default;
  /// Elements in the whole dataset (before any time window).
  virtual std::size_t numElements() const = 0;
  /// First and last stamp (dataset time); an instant at 0 when empty.
  virtual core::TimeRange timeSpan() const = 0;
};

}  // namespace omnimapper::io
