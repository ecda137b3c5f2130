#include "omnimapper/core/data/merged_dataset_reader.h"

#include <map>

namespace omnimapper::core {

Result<std::unique_ptr<MergedDatasetReader>> MergedDatasetReader::create(
    std::vector<std::unique_ptr<DatasetReader>> children, std::vector<std::string> names) {
  if (children.empty()) return Status::Error("merged datasets: no dataset");
  if (names.size() != children.size()) names.resize(children.size(), "dataset");
  std::unique_ptr<MergedDatasetReader> r(new MergedDatasetReader());
  std::vector<std::string> sensors;
  std::map<std::string, std::size_t> owner;  // sensor -> child
  std::vector<std::vector<Timestamp>> stamps;
  for (std::size_t c = 0; c < children.size(); ++c) {
    if (!children[c]) return Status::Error("merged datasets: " + names[c] + " is null");
    DatasetReader& child = *children[c];
    // Read the whole stream once without raw data: only stamps and
    // locations are needed to merge; raw data is loaded on demand.
    ReaderOptions ro;
    ro.load_raw = false;
    if (Status s = child.setOptions(ro); !s) return Status::Error(names[c] + ": " + s.message());
    std::map<std::string, std::size_t> position;  // the child's sensors, merged positions
    for (const std::string& s : child.sensors()) {
      if (auto it = owner.find(s); it != owner.end()) {
        return Status::Error("merged datasets: sensor '" + s + "' is in both " + names[it->second] +
                             " and " + names[c] + " (sensor ids must be unique across datasets)");
      }
      owner.emplace(s, c);
      position.emplace(s, sensors.size());
      sensors.push_back(s);
      r->child_of_sensor_.push_back(c);
      r->elements_.emplace_back();
      stamps.emplace_back();
    }
    while (true) {
      auto e = child.next();
      if (!e.ok()) return Status::Error(names[c] + ": " + e.error());
      if (!e->has_value()) break;
      auto it = position.find((*e)->sensor);
      if (it == position.end()) {
        return Status::Error(names[c] + ": element of sensor '" + (*e)->sensor +
                             "', which the dataset does not list");
      }
      const std::size_t p = it->second;
      if (!stamps[p].empty() && (*e)->stamp < stamps[p].back()) {
        return Status::Error(names[c] + ": sensor '" + (*e)->sensor + "' is not in time order at " +
                             (*e)->stamp.toString() + " s");
      }
      stamps[p].push_back((*e)->stamp);
      r->elements_[p].push_back(std::move(**e));
    }
  }
  r->children_ = std::move(children);
  r->names_ = std::move(names);
  r->setStreamIndex(StreamIndex::merge(std::move(sensors), stamps));
  return r;
}

Element MergedDatasetReader::indexedElement(const StreamIndex::Entry& entry) const {
  Element e = elements_[entry.sensor][entry.record];
  e.release();  // the child's element carries none (read without raw data)
  return e;
}

Result<std::shared_ptr<const RawData>> MergedDatasetReader::loadRaw(const Element& element) {
  // The merged id is the stream position; the child needs its own element
  // (its id and location).
  if (element.id >= streamIndex().size()) {
    return Status::Error("merged datasets: element id " + std::to_string(element.id) +
                         " is not in the merged stream");
  }
  const StreamIndex::Entry& entry = streamIndex()[element.id];
  Element child_element = elements_[entry.sensor][entry.record];
  DatasetReader& child = *children_[child_of_sensor_[entry.sensor]];
  if (Status s = child.load(child_element); !s) return s;
  return child_element.raw;
}

std::map<std::string, Pose3> MergedDatasetReader::sensorExtrinsics() const {
  std::map<std::string, Pose3> out;
  for (const auto& c : children_) {
    for (auto& [k, v] : c->sensorExtrinsics()) out.emplace(k, v);
  }
  return out;
}

std::optional<std::filesystem::path> MergedDatasetReader::groundTruthPath() const {
  for (const auto& c : children_) {
    if (auto p = c->groundTruthPath()) return p;
  }
  return std::nullopt;
}

std::optional<Trajectory> MergedDatasetReader::groundTruth() const {
  for (const auto& c : children_) {
    if (auto t = c->groundTruth()) return t;
  }
  return std::nullopt;
}

std::map<std::string, std::size_t> MergedDatasetReader::skippedInput() const {
  std::map<std::string, std::size_t> out;
  for (std::size_t c = 0; c < children_.size(); ++c) {
    for (auto& [k, v] : children_[c]->skippedInput()) out[names_[c] + ": " + k] += v;
  }
  return out;
}

}  // namespace omnimapper::core
