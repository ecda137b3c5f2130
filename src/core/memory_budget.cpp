#include "omnimapper/core/data/memory_budget.h"

#include <string>

namespace omnimapper::core {

Status MemoryBudget::charge(const Element& element) {
  const std::size_t bytes = element.rawBytes();
  if (bytes == 0) return Status::Ok();
  std::lock_guard<std::mutex> lock(mutex_);
  if (charged_.count(element.id) > 0) return Status::Ok();
  // Compare without overflow: used_ <= limit_ always holds.
  if (bytes > limit_ - used_) {
    ++refusals_;
    return Status::Error("memory budget exceeded: element " + std::to_string(element.id) + " (" +
                         element.sensor + " at " + element.stamp.toString() + ", " +
                         element.location.toString() + ") needs " + std::to_string(bytes) +
                         " bytes, " + std::to_string(used_) + " of " + std::to_string(limit_) +
                         " bytes in use");
  }
  charged_.emplace(element.id, bytes);
  used_ += bytes;
  if (used_ > peak_) peak_ = used_;
  return Status::Ok();
}

void MemoryBudget::release(Element& element) {
  release(element.id);
  element.release();
}

void MemoryBudget::release(ElementId id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = charged_.find(id);
  if (it == charged_.end()) return;
  used_ -= it->second;
  charged_.erase(it);
}

std::size_t MemoryBudget::used() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return used_;
}
std::size_t MemoryBudget::peak() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return peak_;
}
std::size_t MemoryBudget::refusals() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refusals_;
}
std::size_t MemoryBudget::chargedElements() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return charged_.size();
}

}  // namespace omnimapper::core
