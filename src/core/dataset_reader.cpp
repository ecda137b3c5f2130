#include "omnimapper/core/data/dataset_reader.h"

#include <algorithm>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/base/logger.h"

namespace omnimapper::core {

namespace {
constexpr EnumName<ReadMode> kReadModeNames[] = {{ReadMode::kStream, "stream"},
                                                 {ReadMode::kTimeWindow, "time_window"}};
}  // namespace

std::string toString(ReadMode mode) { return enumName(kReadModeNames, mode); }

Result<ReadMode> parseReadMode(const std::string& text) {
  return parseEnum(kReadModeNames, text, "read mode");
}

Status ReaderOptions::validate() const {
  if (mode == ReadMode::kTimeWindow && end < start) {
    return Status::Error("reader time window: end " + end.toString() + " is before start " +
                         start.toString());
  }
  return Status::Ok();
}

StreamIndex::StreamIndex(std::vector<std::string> sensors, std::vector<Entry> entries)
    : sensors_(std::move(sensors)), entries_(std::move(entries)), positions_(sensors_.size()) {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    positions_[entries_[i].sensor].push_back(i);
    if (i > 0 && entries_[i].stamp < entries_[i - 1].stamp) time_ordered_ = false;
  }
}

StreamIndex StreamIndex::merge(std::vector<std::string> sensors,
                               const std::vector<std::vector<Timestamp>>& stamps) {
  std::vector<Entry> entries;
  for (std::size_t s = 0; s < stamps.size(); ++s) {
    for (std::size_t r = 0; r < stamps[s].size(); ++r) {
      entries.push_back(
          {stamps[s][r], static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(r)});
    }
  }
  // Stable: entries were appended by sensor, then record, which breaks ties.
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.stamp < b.stamp; });
  return StreamIndex(std::move(sensors), std::move(entries));
}

std::optional<std::size_t> StreamIndex::sensorPosition(const std::string& sensor) const {
  const auto it = std::find(sensors_.begin(), sensors_.end(), sensor);
  if (it == sensors_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - sensors_.begin());
}

DatasetExtent StreamIndex::extent() const {
  DatasetExtent e;
  e.elements = entries_.size();
  if (!entries_.empty()) e.span = TimeRange::between(entries_.front().stamp, entries_.back().stamp);
  return e;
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

std::optional<DatasetExtent> DatasetReader::extent() const {
  if (!indexed_) return std::nullopt;
  return index_.extent();
}

void DatasetReader::setStreamIndex(StreamIndex index) {
  index_ = std::move(index);
  indexed_ = true;
  cursor_ = 0;
  sensor_cursors_.assign(index_.sensors().size(), 0);
  cursors_placed_ = false;
}

Element DatasetReader::indexedElement(const StreamIndex::Entry& /*entry*/) const { return {}; }

Element DatasetReader::elementAt(std::size_t position) const {
  const StreamIndex::Entry& entry = index_[position];
  Element e = indexedElement(entry);
  e.id = position;
  e.stamp = entry.stamp;
  e.sensor = index_.sensors()[entry.sensor];
  return e;
}

// The window start is looked up once, by binary search when the stream is in
// time order (setOptions comes before the first next()); the base's pull()
// still skips what lies before it when the stream is not.
void DatasetReader::placeCursors() {
  if (cursors_placed_) return;
  cursors_placed_ = true;
  std::size_t first = 0;
  if (options_.mode == ReadMode::kTimeWindow && index_.timeOrdered()) {
    std::size_t lo = 0, hi = index_.size();
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (index_[mid].stamp < options_.start) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    first = lo;
  }
  cursor_ = first;
  for (std::size_t s = 0; s < sensor_cursors_.size(); ++s) {
    const auto& pos = index_.positionsOf(s);
    sensor_cursors_[s] =
        static_cast<std::size_t>(std::lower_bound(pos.begin(), pos.end(), first) - pos.begin());
  }
}

Result<std::optional<Element>> DatasetReader::readNext() {
  if (!indexed_) {
    return Status::Error("dataset reader: no stream index and no readNext() of its own");
  }
  placeCursors();
  if (cursor_ >= index_.size()) return std::optional<Element>();
  return std::optional<Element>(elementAt(cursor_++));
}

Result<std::optional<Element>> DatasetReader::readNext(const std::string& sensor) {
  if (!indexed_) {
    return Status::Error("dataset reader: no stream index and no readNext(sensor) of its own");
  }
  placeCursors();
  const auto s = index_.sensorPosition(sensor);
  if (!s) return Status::Error("dataset reader: unknown sensor '" + sensor + "'");
  const auto& positions = index_.positionsOf(*s);
  std::size_t& c = sensor_cursors_[*s];
  if (c >= positions.size()) return std::optional<Element>();
  return std::optional<Element>(elementAt(positions[c++]));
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
