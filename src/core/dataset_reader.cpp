#include "omnimapper/core/data/dataset_reader.h"

#include <algorithm>

#include "omnimapper/core/base/logger.h"

namespace omnimapper::core {

std::string toString(ReadMode mode) {
  return mode == ReadMode::kTimeWindow ? "time_window" : "stream";
}

Result<ReadMode> parseReadMode(const std::string& text) {
  if (text == "stream") return ReadMode::kStream;
  if (text == "time_window") return ReadMode::kTimeWindow;
  return Status::Error("unknown read mode '" + text + "'; expected stream or time_window");
}

Status ReaderOptions::validate() const {
  if (mode == ReadMode::kTimeWindow && end < start) {
    return Status::Error("reader time window: end " + end.toString() + " is before start " +
                         start.toString());
  }
  return Status::Ok();
}

Status DatasetReader::setOptions(const ReaderOptions& options) {
  if (Status s = options.validate(); !s) return s;
  options_ = options;
  return Status::Ok();
}

Result<std::optional<Element>> DatasetReader::next() {
  if (ended_) return std::optional<Element>();
  return pull([this] { return readNext(); }, ended_);
}

Result<std::optional<Element>> DatasetReader::next(const std::string& sensor) {
  const std::vector<std::string> known = sensors();
  if (std::find(known.begin(), known.end(), sensor) == known.end()) {
    std::string msg = "unknown sensor '" + sensor + "'; the dataset has:";
    for (const auto& s : known) msg += " " + s;
    return Status::Error(msg);
  }
  bool ended = ended_sensors_.count(sensor) > 0;
  if (ended) return std::optional<Element>();
  auto r = pull([this, &sensor] { return readNext(sensor); }, ended);
  if (ended) ended_sensors_.insert(sensor);
  return r;
}

Result<std::optional<Element>> DatasetReader::pull(
    const std::function<Result<std::optional<Element>>()>& read, bool& ended) {
  const bool window = options_.mode == ReadMode::kTimeWindow;
  while (true) {
    Result<std::optional<Element>> r = read();
    if (!r.ok()) return r;
    if (!r->has_value()) {
      ended = true;
      return r;
    }
    Element& e = **r;
    // Elements come in time order, so the first one past the end closes the
    // cursor; the ones before the start are skipped.
    if (window && e.stamp < options_.start) continue;
    if (window && e.stamp > options_.end) {
      ended = true;
      return std::optional<Element>();
    }
    if (Status s = prepareRaw(e); !s) return s;
    return r;
  }
}

Status DatasetReader::prepareRaw(Element& e) {
  if (!options_.load_raw) {
    e.release();
    return Status::Ok();
  }
  if (!e.hasRaw()) {
    auto raw = loadRaw(e);
    if (!raw.ok()) return raw.status();
    e.raw = std::move(raw).value();
  }
  if (budget_ && e.hasRaw()) {
    if (Status s = budget_->charge(e); !s) {
      // Eager mode degrades to lazy for this element instead of failing the
      // run: the location stays set, so a consumer can load() it once memory
      // has been released. The refusal is counted by the budget.
      if (budget_->refusals() == 1) namedLogger("core")->warn("{}", s.message());
      e.release();
    }
  }
  return Status::Ok();
}

Status DatasetReader::load(Element& element) {
  if (element.hasRaw()) return Status::Ok();
  auto raw = loadRaw(element);
  if (!raw.ok()) return raw.status();
  element.raw = std::move(raw).value();
  if (budget_) {
    if (Status s = budget_->charge(element); !s) {
      element.release();
      return s;
    }
  }
  return Status::Ok();
}

}  // namespace omnimapper::core
