#include "omnimapper/core/data/data_batch.h"

#include "omnimapper/core/base/check.h"

namespace omnimapper::core {

bool DataBatch::push(Element element, End end) {
  if (!ids_.insert(element.id).second) return false;
  if (end == End::kFront) {
    elements_.push_front(std::move(element));
  } else {
    elements_.push_back(std::move(element));
  }
  return true;
}

std::optional<Element> DataBatch::pop(End end) {
  if (elements_.empty()) return std::nullopt;
  Element e = std::move(end == End::kFront ? elements_.front() : elements_.back());
  if (end == End::kFront) {
    elements_.pop_front();
  } else {
    elements_.pop_back();
  }
  ids_.erase(e.id);
  return e;
}

bool DataBatch::pushBack(Element element) { return push(std::move(element), End::kBack); }
bool DataBatch::pushFront(Element element) { return push(std::move(element), End::kFront); }
std::optional<Element> DataBatch::popFront() { return pop(End::kFront); }
std::optional<Element> DataBatch::popBack() { return pop(End::kBack); }

const Element& DataBatch::front() const {
  OMNIMAPPER_CHECK(!elements_.empty(), "DataBatch::front on an empty batch");
  return elements_.front();
}

const Element& DataBatch::back() const {
  OMNIMAPPER_CHECK(!elements_.empty(), "DataBatch::back on an empty batch");
  return elements_.back();
}

void DataBatch::clear() {
  elements_.clear();
  ids_.clear();
}

std::size_t DataBatch::releaseRaw(const std::function<bool(const Element&)>& done,
                                  MemoryBudget* budget) {
  std::size_t released = 0;
  for (Element& e : elements_) {
    if (!e.hasRaw() || !done(e)) continue;
    if (budget != nullptr) {
      budget->release(e);
    } else {
      e.release();
    }
    ++released;
  }
  return released;
}

}  // namespace omnimapper::core
