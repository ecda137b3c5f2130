// DataBatch: the elements waiting to be processed (ModuSLAM's data batch), a
// double-ended queue plus a hash set of their ids.
//
// Complexity: pushFront/pushBack/popFront/popBack and contains() are O(1)
// (amortised for the pushes); releaseRaw() is O(n). Order is exactly the
// push order: the batch never sorts -- readers deliver elements in time
// order, and a consumer that pushes an element back to the front (to retry
// it later) gets it again first.
//
// Ids are unique inside a batch: pushing an id already present is refused
// (returns false) so an element is never processed twice.
// Not thread-safe: owned by the run loop.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <optional>
#include <unordered_set>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/data/memory_budget.h"

namespace omnimapper::core {

class DataBatch {
 public:
  using const_iterator = std::deque<Element>::const_iterator;

  /// False (and nothing inserted) when an element with the same id is present.
  bool pushBack(Element element);
  bool pushFront(Element element);
  /// nullopt when empty.
  std::optional<Element> popFront();
  std::optional<Element> popBack();

  /// CHECK-fails (abort) when empty.
  const Element& front() const;
  const Element& back() const;

  bool contains(ElementId id) const { return ids_.count(id) > 0; }
  std::size_t size() const { return elements_.size(); }
  bool empty() const { return elements_.empty(); }
  void clear();
  const_iterator begin() const { return elements_.begin(); }
  const_iterator end() const { return elements_.end(); }

  /// Drops the raw data of every element for which `done` returns true (for
  /// example "its factors exist"), un-charging `budget` when given. Returns
  /// the number of elements released. Locations are kept, so the data can be
  /// reloaded with DatasetReader::load.
  std::size_t releaseRaw(const std::function<bool(const Element&)>& done,
                         MemoryBudget* budget = nullptr);

 private:
  enum class End { kFront, kBack };
  bool push(Element element, End end);
  std::optional<Element> pop(End end);

  std::deque<Element> elements_;
  std::unordered_set<ElementId> ids_;
};

}  // namespace omnimapper::core
