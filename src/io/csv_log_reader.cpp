#include "omnimapper/io/csv_log_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <set>

#include "io_logger.h"
#include "omnimapper/io/text_fields.h"
#include "suggest.h"

namespace omnimapper::io {

using core::Result;
using core::Status;
using core::Timestamp;

namespace {

std::string where(const std::filesystem::path& file, std::uint64_t line) {
  return file.filename().string() + ":" + std::to_string(line) + ": ";
}

bool isSkippable(const std::string& trimmed) { return trimmed.empty() || trimmed[0] == '#'; }

Result<Timestamp> parseStamp(const std::string& text, bool in_ns) {
  if (!in_ns) return parseSecondsExact(text);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    return Status::Error("'" + text + "' is not an integer number of nanoseconds");
  }
  return Timestamp(static_cast<std::int64_t>(v));
}

// One data line: the stamp and the values after it.
Status parseRecord(const std::string& text, const std::filesystem::path& file, std::uint64_t line,
                   const std::vector<std::string>& header, bool in_ns, Timestamp* stamp,
                   std::vector<double>* values) {
  const std::vector<std::string> fields = splitCommaFields(text);
  if (fields.size() != header.size()) {
    return Status::Error(where(file, line) + "expected " + std::to_string(header.size()) +
                         " comma-separated fields (" + detail::joinNames(header, ",") +
                         "), found " + std::to_string(fields.size()));
  }
  auto t = parseStamp(fields[0], in_ns);
  if (!t.ok()) {
    return Status::Error(where(file, line) + "time column '" + header[0] + "': " + t.error());
  }
  *stamp = *t;
  values->clear();
  values->reserve(fields.size() - 1);
  for (std::size_t k = 1; k < fields.size(); ++k) {
    char* end = nullptr;
    const double v = std::strtod(fields[k].c_str(), &end);
    if (fields[k].empty() || end != fields[k].c_str() + fields[k].size() || !std::isfinite(v)) {
      return Status::Error(where(file, line) + "column '" + header[k] + "': '" + fields[k] +
                           "' is not a finite number");
    }
    values->push_back(v);
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<CsvLogReader>> CsvLogReader::open(const CsvLogOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (options.folder.empty()) return Status::Error("csv_log: no dataset folder given (path)");
  if (!fs::is_directory(options.folder, ec)) {
    return Status::Error(
        "csv_log: dataset folder '" + options.folder.string() +
        (fs::exists(options.folder, ec) ? "' is not a folder" : "' does not exist"));
  }
  std::map<std::string, fs::path> found;
  for (const auto& entry : fs::directory_iterator(options.folder, ec)) {
    if (entry.is_regular_file(ec) && entry.path().extension() == ".csv") {
      found.emplace(entry.path().stem().string(), entry.path());
    }
  }
  if (ec)
    return Status::Error("csv_log: cannot list '" + options.folder.string() + "': " + ec.message());
  std::vector<std::string> ids;
  if (options.sensors.empty()) {
    for (const auto& [id, p] : found) ids.push_back(id);
    if (ids.empty()) {
      return Status::Error("csv_log: no <sensor>.csv files in '" + options.folder.string() + "'");
    }
  } else {
    std::vector<std::string> have;
    for (const auto& [id, p] : found) have.push_back(id);
    for (const std::string& id : options.sensors) {
      if (!found.count(id)) {
        return Status::Error(
            "csv_log: sensor '" + id + "': no file " + (options.folder / (id + ".csv")).string() +
            detail::didYouMean(id, have) + " (files: " + detail::joinNames(have) + ")");
      }
      ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  }

  std::unique_ptr<CsvLogReader> reader(new CsvLogReader());
  if (const fs::path gt = options.folder / "ground_truth.tum"; fs::is_regular_file(gt, ec)) {
    reader->ground_truth_ = gt;
  }
  for (const std::string& id : ids) {
    SensorFile f;
    f.id = id;
    f.path = found.at(id);
    if (Status s = reader->index(f, options.error_policy); !s) return s;
    reader->files_.push_back(std::move(f));
  }
  // Merge: by stamp, then sensor id (files_ is sorted), then file order.
  for (std::size_t s = 0; s < reader->files_.size(); ++s) {
    const auto& recs = reader->files_[s].records;
    for (std::size_t r = 0; r < recs.size(); ++r) {
      reader->merged_.push_back({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(r)});
    }
  }
  std::stable_sort(reader->merged_.begin(), reader->merged_.end(), [&](const Ref& a, const Ref& b) {
    return reader->files_[a.sensor].records[a.record].stamp <
           reader->files_[b.sensor].records[b.record].stamp;
  });
  for (auto& f : reader->files_) f.ids.resize(f.records.size());
  for (std::size_t i = 0; i < reader->merged_.size(); ++i) {
    const Ref& r = reader->merged_[i];
    reader->files_[r.sensor].ids[r.record] = i;
  }
  reader->stats_.records = reader->merged_.size();
  return reader;
}

Status CsvLogReader::index(SensorFile& f, OrderPolicy policy) {
  std::ifstream in(f.path, std::ios::binary);
  if (!in) return Status::Error("csv_log: cannot open '" + f.path.string() + "'");
  std::string text;
  std::uint64_t offset = 0, line = 0;
  std::vector<std::string> header;
  std::size_t malformed = 0, unsorted = 0, duplicates = 0;
  std::string first_problem;
  std::vector<double> scratch;  // values are checked while indexing, not kept

  while (std::getline(in, text)) {
    const std::uint64_t here = offset;
    offset += text.size() + 1;
    ++line;
    const std::string trimmed = trimBlanks(text);
    if (header.empty()) {
      if (trimmed.empty()) continue;
      std::string h = trimmed;
      if (h[0] == '#') h = trimBlanks(h.substr(1));
      header = splitCommaFields(h);
      const std::string& t = header[0];
      if (t == "t_ns" || t == "stamp_ns" || t == "timestamp_ns") {
        f.time_in_ns = true;
      } else if (t != "t" && t != "time" && t != "timestamp" && t != "stamp") {
        return Status::Error(where(f.path, line) +
                             "the header's first column must be the time (t, time, timestamp in "
                             "seconds, or t_ns, stamp_ns in nanoseconds), found '" +
                             t + "'");
      }
      std::set<std::string> seen;
      for (const std::string& c : header) {
        if (c.empty())
          return Status::Error(where(f.path, line) + "empty column name in the header");
        if (!seen.insert(c).second) {
          return Status::Error(where(f.path, line) + "column '" + c + "' appears twice");
        }
      }
      continue;
    }
    if (isSkippable(trimmed)) continue;
    Record r;
    r.offset = here;
    r.line = line;
    if (Status s = parseRecord(text, f.path, line, header, f.time_in_ns, &r.stamp, &scratch); !s) {
      if (policy == OrderPolicy::kFail) return Status::Error("csv_log: " + s.message());
      if (first_problem.empty()) first_problem = s.message();
      ++malformed;
      continue;
    }
    if (!f.records.empty() && r.stamp <= f.records.back().stamp &&
        policy != OrderPolicy::kReorder) {
      const Record& prev = f.records.back();
      const bool dup = r.stamp == prev.stamp;
      if (policy == OrderPolicy::kFail) {
        return Status::Error("csv_log: " + where(f.path, line) + "timestamp " + r.stamp.toString() +
                             " s " + (dup ? "repeats" : "is before") + " the one at line " +
                             std::to_string(prev.line) + " (" + prev.stamp.toString() +
                             " s); stamps must increase (error_policy: skip or reorder)");
      }
      ++(dup ? duplicates : unsorted);
      if (first_problem.empty()) {
        first_problem =
            where(f.path, line) + (dup ? "duplicate" : "unsorted") + " stamp " + r.stamp.toString();
      }
      continue;
    }
    f.records.push_back(r);
  }
  if (header.empty()) {
    return Status::Error("csv_log: " + f.path.filename().string() +
                         ": empty file (expected a header line such as t,x,y)");
  }
  if (policy == OrderPolicy::kReorder) {
    std::vector<std::size_t> order(f.records.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return f.records[a].stamp < f.records[b].stamp;
    });
    std::vector<Record> sorted;
    sorted.reserve(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const Record& r = f.records[order[k]];
      if (!sorted.empty() && r.stamp == sorted.back().stamp) {
        ++duplicates;
        if (first_problem.empty()) {
          first_problem = where(f.path, r.line) + "duplicate stamp " + r.stamp.toString();
        }
        continue;
      }
      if (order[k] != k) ++stats_.reordered;
      sorted.push_back(r);
    }
    f.records = std::move(sorted);
  }
  std::vector<std::string> values(header.begin() + 1, header.end());
  f.columns = std::make_shared<const std::vector<std::string>>(std::move(values));
  stats_.malformed_skipped += malformed;
  stats_.dropped_unsorted += unsorted;
  stats_.dropped_duplicates += duplicates;
  if (malformed + unsorted + duplicates > 0) {
    detail::ioLogger().warn(
        "csv_log: {}: dropped {} malformed, {} unsorted and {} duplicate records (first: {})",
        f.path.filename().string(), malformed, unsorted, duplicates, first_problem);
  }
  return Status::Ok();
}

std::vector<std::string> CsvLogReader::sensors() const {
  std::vector<std::string> out;
  for (const auto& f : files_) out.push_back(f.id);
  return out;
}

core::TimeRange CsvLogReader::timeSpan() const {
  if (merged_.empty()) return core::TimeRange{};
  const Ref& a = merged_.front();
  const Ref& b = merged_.back();
  return core::TimeRange::between(files_[a.sensor].records[a.record].stamp,
                                  files_[b.sensor].records[b.record].stamp);
}

std::vector<std::string> CsvLogReader::columns(const std::string& sensor) const {
  for (const auto& f : files_) {
    if (f.id == sensor) return *f.columns;
  }
  return {};
}

core::Element CsvLogReader::makeElement(std::size_t sensor, std::size_t record) const {
  const SensorFile& f = files_[sensor];
  const Record& r = f.records[record];
  core::Element e;
  e.id = f.ids[record];
  e.stamp = r.stamp;
  e.sensor = f.id;
  e.location.path = f.path.string();
  e.location.byte_offset = r.offset;
  e.location.line = r.line;
  e.location.index = record;
  return e;
}

Result<std::optional<core::Element>> CsvLogReader::readNext() {
  if (cursor_ >= merged_.size()) return std::optional<core::Element>();
  const Ref r = merged_[cursor_++];
  return std::optional<core::Element>(makeElement(r.sensor, r.record));
}

Result<std::optional<core::Element>> CsvLogReader::readNext(const std::string& sensor) {
  for (std::size_t s = 0; s < files_.size(); ++s) {
    SensorFile& f = files_[s];
    if (f.id != sensor) continue;
    if (f.cursor >= f.records.size()) return std::optional<core::Element>();
    return std::optional<core::Element>(makeElement(s, f.cursor++));
  }
  return Status::Error("csv_log: unknown sensor '" + sensor + "'");
}

Result<std::shared_ptr<const core::RawData>> CsvLogReader::loadRaw(const core::Element& element) {
  SensorFile* f = nullptr;
  for (auto& candidate : files_) {
    if (candidate.id == element.sensor) f = &candidate;
  }
  if (f == nullptr)
    return Status::Error("csv_log: element of unknown sensor '" + element.sensor + "'");
  if (element.location.byte_offset == core::ElementLocation::kUnset) {
    return Status::Error("csv_log: element " + std::to_string(element.id) + " has no location");
  }
  if (!f->stream.is_open()) {
    f->stream.open(f->path, std::ios::binary);
    if (!f->stream) return Status::Error("csv_log: cannot reopen '" + f->path.string() + "'");
  }
  f->stream.clear();
  f->stream.seekg(static_cast<std::streamoff>(element.location.byte_offset));
  std::string text;
  if (!f->stream || !std::getline(f->stream, text)) {
    return Status::Error("csv_log: " + element.location.toString() + ": cannot read the record");
  }
  Timestamp stamp;
  std::vector<double> values;
  std::vector<std::string> header{"t"};
  header.insert(header.end(), f->columns->begin(), f->columns->end());
  const std::uint64_t line =
      element.location.line == core::ElementLocation::kUnset ? 0 : element.location.line;
  if (Status s = parseRecord(text, f->path, line, header, f->time_in_ns, &stamp, &values); !s) {
    return Status::Error("csv_log: " + s.message() + " (file changed since it was opened?)");
  }
  if (stamp != element.stamp) {
    return Status::Error("csv_log: " + where(f->path, line) + "stamp " + stamp.toString() +
                         " differs from the indexed " + element.stamp.toString() +
                         " (file changed since it was opened?)");
  }
  return std::shared_ptr<const core::RawData>(
      std::make_shared<NumericRecord>(f->columns, std::move(values)));
}

Status registerCsvLogReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "csv_log",
      [](const std::string& /*name*/,
         const core::ParameterMap& p) -> Result<std::unique_ptr<core::DatasetReader>> {
        if (Status s = p.checkKnownKeys({"path", "error_policy", "sensors"}); !s) return s;
        auto path = p.getString("path");
        if (!path.ok()) return path.status();
        auto policy_text = p.getString("error_policy", "fail");
        if (!policy_text.ok()) return policy_text.status();
        auto policy = parseOrderPolicy(*policy_text);
        if (!policy.ok())
          return Status::Error(p.describeKey("error_policy") + ": " + policy.error());
        auto sensors = p.getString("sensors", "");
        if (!sensors.ok()) return sensors.status();
        CsvLogOptions o;
        o.folder = *path;
        o.error_policy = *policy;
        std::string list = *sensors;
        std::size_t start = 0;
        while (start < list.size()) {
          const std::size_t comma = list.find(',', start);
          const std::string id = trimBlanks(
              list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
          if (!id.empty()) o.sensors.push_back(id);
          if (comma == std::string::npos) break;
          start = comma + 1;
        }
        auto reader = CsvLogReader::open(o);
        if (!reader.ok()) return reader.status();
        return std::unique_ptr<core::DatasetReader>(std::move(reader).value());
      });
}

}  // namespace omnimapper::io
