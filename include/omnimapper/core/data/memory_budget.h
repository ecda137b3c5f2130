// MemoryBudget: an upper bound on the bytes of raw measurement data held in
// memory at once. Readers charge every raw payload they hand out; consumers
// release it once its factors exist. A charge that would exceed the limit is
// refused with an error that gives the numbers -- the budget is never
// exceeded silently, and refusals are counted for the run summary.
//
// Accounting is per element id: charging an id already charged is a no-op
// (copies of an Element share one payload), releasing an unknown id is a
// no-op. Thread-safe: all methods may be called from any thread.
#pragma once

#include <cstddef>
#include <limits>
#include <mutex>
#include <unordered_map>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

class MemoryBudget {
 public:
  static constexpr std::size_t kUnlimited = std::numeric_limits<std::size_t>::max();

  /// `limit_bytes` of raw data may be held at once (kUnlimited: no limit, but
  /// usage and peak are still tracked).
  explicit MemoryBudget(std::size_t limit_bytes = kUnlimited) : limit_(limit_bytes) {}

  /// Accounts `element`'s raw bytes. Error (and nothing charged) when the
  /// total would exceed the limit; OK for an element without raw data.
  Status charge(const Element& element);
  /// Un-accounts the element's bytes and drops its raw data (Element::release).
  void release(Element& element);
  /// Un-accounts by id only (the Element copy is elsewhere).
  void release(ElementId id);

  std::size_t limit() const { return limit_; }
  std::size_t used() const;
  std::size_t peak() const;
  std::size_t refusals() const;
  std::size_t chargedElements() const;

 private:
  const std::size_t limit_;
  mutable std::mutex mutex_;
  std::unordered_map<ElementId, std::size_t> charged_;
  std::size_t used_ = 0;
  std::size_t peak_ = 0;
  std::size_t refusals_ = 0;
};

}  // namespace omnimapper::core
