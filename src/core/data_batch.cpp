#include "omnimapper/core/data/data_batch.h"

#include "omnimapper/core/base/check.h"



namespace omnimapper::core {

bool DataBatch::pushBack(Element element) {
  if (!ids_.insert(element.id).second) return false;
  elements_.push_back(std::move(element));
  return true;
}

bool DataBatch::pushFront(Element element) {
  if (!ids_.insert(element.id).second) return false;
  elements_.push_front(std::move(element));
  return true;
}

std::optional<Element> DataBatch::popFront() {
  if (elements_.empty()) return std::nullopt;
  Element e = std::move(elements_.front());
  elements_.pop_front();
  ids_.erase(e.id);
  return e;
}

std::optional<Element> DataBatch::popBack() {
  if (elements_.empty()) return std::nullopt;
  Element e = std::move(elements_.back());
  elements_.pop_back();
  ids_.erase(e.id);
  return e;
}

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
