// CsvTestReader: a minimal DatasetReader over a CSV file the tests write,
// one element per line "stamp_ns,sensor,payload". It records each element's
// byte offset and line, and load() re-reads the payload from there -- the
// lazy-loading path real readers use.
#pragma once

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "omnimapper/core/data/dataset_reader.h"

namespace omnimapper::testing {

struct TextPayload : core::RawData {
  explicit TextPayload(std::string t) : text(std::move(t)) {}
  std::size_t byteSize() const override { return sizeof(*this) + text.capacity(); }
  std::string text;
};

class CsvTestReader : public core::DatasetReader {
 public:
  explicit CsvTestReader(std::string path) : path_(std::move(path)), all_(path_) {
    std::ifstream in(path_);
    std::string line;
    while (std::getline(in, line)) {
      if (auto p = parse(line)) sensors_[p->sensor] = true;
    }
  }

  std::vector<std::string> sensors() const override {
    std::vector<std::string> out;
    for (const auto& [s, b] : sensors_) out.push_back(s);
    return out;
  }
  std::size_t loads() const { return loads_; }

 protected:
  core::Result<std::optional<core::Element>> readNext() override { return readFrom(all_, ""); }
  core::Result<std::optional<core::Element>> readNext(const std::string& sensor) override {
    auto it = per_sensor_.find(sensor);
    if (it == per_sensor_.end()) it = per_sensor_.emplace(sensor, Cursor(path_)).first;
    return readFrom(it->second, sensor);
  }
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& e) override {
    ++loads_;
    std::ifstream in(e.location.path);
    if (!in) return core::Status::Error("cannot open " + e.location.path);
    in.seekg(static_cast<std::streamoff>(e.location.byte_offset));
    std::string line;
    if (!std::getline(in, line))
      return core::Status::Error(e.location.toString() + ": cannot read");
    auto p = parse(line);
    if (!p || p->stamp != e.stamp || p->sensor != e.sensor) {
      return core::Status::Error(e.location.toString() + ": record does not match element " +
                                 std::to_string(e.id));
    }
    return std::shared_ptr<const core::RawData>(std::make_shared<TextPayload>(p->payload));
  }

 private:
  struct Parsed {
    core::Timestamp stamp;
    std::string sensor, payload;
  };
  struct Cursor {
    explicit Cursor(const std::string& path) : in(path) {}
    std::ifstream in;
    std::uint64_t line = 0;
  };

  static std::optional<Parsed> parse(const std::string& line) {
    std::istringstream is(line);
    std::string stamp, sensor, payload;
    if (!std::getline(is, stamp, ',') || !std::getline(is, sensor, ',') ||
        !std::getline(is, payload)) {
      return std::nullopt;
    }
    return Parsed{core::Timestamp(std::stoll(stamp)), sensor, payload};
  }

  // Ids are line numbers - 1, so every cursor gives an element the same id.
  core::Result<std::optional<core::Element>> readFrom(Cursor& c, const std::string& sensor) {
    std::string line;
    while (true) {
      const auto offset = static_cast<std::uint64_t>(c.in.tellg());
      if (!std::getline(c.in, line)) return std::optional<core::Element>();
      ++c.line;
      auto p = parse(line);
      if (!p) return core::Status::Error(path_ + ":" + std::to_string(c.line) + ": malformed line");
      const core::ElementId id = c.line - 1;
      if (!sensor.empty() && p->sensor != sensor) continue;
      core::Element e;
      e.id = id;
      e.stamp = p->stamp;
      e.sensor = p->sensor;
      e.location.path = path_;
      e.location.byte_offset = offset;
      e.location.line = c.line;
      e.raw = std::make_shared<TextPayload>(p->payload);  // parsed anyway: hand it out
      return std::optional<core::Element>(std::move(e));
    }
  }

  std::string path_;
  Cursor all_;
  std::map<std::string, Cursor> per_sensor_;
  std::map<std::string, bool> sensors_;
  std::size_t loads_ = 0;
};

}  // namespace omnimapper::testing
