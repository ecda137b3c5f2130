#include "omnimapper/plugins/csv_log_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include "dataset_folder.h"
#include "omnimapper/core/base/suggest.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/text_fields.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

std::string where(const std::filesystem::path& file, std::uint64_t line) {
  return file.filename().string() + ":" + std::to_string(line) + ": ";
}

bool isSkippable(const std::string& trimmed) { return trimmed.empty() || trimmed[0] == '#'; }

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string m = core::closestMatch(word, candidates);
  return m.empty() ? std::string() : "; did you mean '" + m + "'?";
}

Result<Timestamp> parseStamp(const std::string& text, bool in_ns) {
  if (!in_ns) return io::parseSecondsExact(text);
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
  const std::vector<std::string> fields = io::splitCommaFields(text);
  if (fields.size() != header.size()) {
    return Status::Error(where(file, line) + "expected " + std::to_string(header.size()) +
                         " comma-separated fields (" + io::joinNames(header, ",") + "), found " +
                         std::to_string(fields.size()));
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

// The header line: column names, the first the time column (seconds or ns).
Status parseHeader(const std::string& trimmed, const std::string& at,
                   std::vector<std::string>* header, bool* time_in_ns) {
  std::string h = trimmed;
  if (h[0] == '#') h = io::trimBlanks(h.substr(1));
  *header = io::splitCommaFields(h);
  const std::string& t = header->front();
  if (t == "t_ns" || t == "stamp_ns" || t == "timestamp_ns") {
    *time_in_ns = true;
  } else if (t != "t" && t != "time" && t != "timestamp" && t != "stamp") {
    return Status::Error(at +
                         "the header's first column must be the time (t, time, timestamp in "
                         "seconds, or t_ns, stamp_ns in nanoseconds), found '" +
                         t + "'");
  }
  std::set<std::string> seen;
  for (const std::string& c : *header) {
    if (c.empty()) return Status::Error(at + "empty column name in the header");
    if (!seen.insert(c).second) return Status::Error(at + "column '" + c + "' appears twice");
  }
  return Status::Ok();
}

// The sensor ids to read: every <id>.csv in the folder, or the requested ones.
Result<std::map<std::string, std::filesystem::path>> sensorFiles(const CsvLogOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (options.folder.empty()) return Status::Error("csv_log: no dataset folder given (path)");
  if (Status s = detail::checkDatasetFolder("csv_log", "dataset", options.folder); !s) return s;
  std::map<std::string, fs::path> found;
  for (const auto& entry : fs::directory_iterator(options.folder, ec)) {
    if (entry.is_regular_file(ec) && entry.path().extension() == ".csv") {
      found.emplace(entry.path().stem().string(), entry.path());
    }
  }
  if (ec)
    return Status::Error("csv_log: cannot list '" + options.folder.string() + "': " + ec.message());
  if (options.sensors.empty()) {
    if (found.empty()) {
      return Status::Error("csv_log: no <sensor>.csv files in '" + options.folder.string() + "'");
    }
    return found;
  }
  std::vector<std::string> have;
  for (const auto& [id, p] : found) have.push_back(id);
  std::map<std::string, fs::path> chosen;
  for (const std::string& id : options.sensors) {
    if (!found.count(id)) {
      return Status::Error("csv_log: sensor '" + id + "': no file " +
                           (options.folder / (id + ".csv")).string() + didYouMean(id, have) +
                           " (files: " + io::joinNames(have) + ")");
    }
    chosen.emplace(id, found.at(id));
  }
  return chosen;
}

}  // namespace

Result<std::unique_ptr<CsvLogReader>> CsvLogReader::open(const CsvLogOptions& options) {
  namespace fs = std::filesystem;
  auto files = sensorFiles(options);
  if (!files.ok()) return files.status();

  std::unique_ptr<CsvLogReader> reader(new CsvLogReader());
  std::error_code ec;
  if (const fs::path gt = options.folder / "ground_truth.tum"; fs::is_regular_file(gt, ec)) {
    reader->ground_truth_ = gt;
  }
  std::vector<std::string> ids;
  std::vector<std::vector<Timestamp>> stamps;
  for (const auto& [id, path] : *files) {  // sorted by id
    SensorFile f;
    f.id = id;
    f.path = path;
    if (Status s = reader->index(f, options.error_policy); !s) return s;
    ids.push_back(id);
    stamps.emplace_back();
    for (const Record& r : f.records) stamps.back().push_back(r.stamp);
    reader->files_.push_back(std::move(f));
  }
  // Merge: by stamp, then sensor id (files_ is sorted), then file order.
  reader->setStreamIndex(core::StreamIndex::merge(std::move(ids), stamps));
  reader->stats_.records = reader->streamIndex().size();
  return reader;
}

// Reads the header and every record line (stamps checked, values parsed and
// dropped); malformed lines are an error (fail) or counted.
Status CsvLogReader::readRecords(SensorFile& f, io::OrderPolicy policy, std::size_t* malformed,
                                 std::string* first_problem) {
  auto lines = io::LineSource::openPlain(f.path);
  if (!lines.ok()) return Status::Error("csv_log: " + lines.error());
  std::vector<double> scratch;  // values are checked while indexing, not kept
  const Status read = lines->forEach("csv_log: ", [&](const std::string& text) {
    const std::uint64_t line = lines->lineNumber();
    const std::string trimmed = io::trimBlanks(text);
    if (f.header.empty()) {
      if (trimmed.empty()) return Status::Ok();
      return parseHeader(trimmed, where(f.path, line), &f.header, &f.time_in_ns);
    }
    if (isSkippable(trimmed)) return Status::Ok();
    Record r;
    r.offset = lines->lineOffset();
    r.line = line;
    if (Status s = parseRecord(text, f.path, line, f.header, f.time_in_ns, &r.stamp, &scratch);
        !s) {
      if (policy == io::OrderPolicy::kFail) return Status::Error("csv_log: " + s.message());
      if (first_problem->empty()) *first_problem = s.message();
      ++*malformed;
      return Status::Ok();
    }
    f.records.push_back(r);
    return Status::Ok();
  });
  if (!read) return read;
  if (f.header.empty()) {
    return Status::Error("csv_log: " + f.path.filename().string() +
                         ": empty file (expected a header line such as t,x,y)");
  }
  return Status::Ok();
}

Status CsvLogReader::index(SensorFile& f, io::OrderPolicy policy) {
  std::size_t malformed = 0;
  std::string first_problem;
  if (Status s = readRecords(f, policy, &malformed, &first_problem); !s) return s;
  io::OrderCounts order;
  auto at = [&](const Record& r) { return where(f.path, r.line); };
  auto ref = [](const Record& r) { return "at line " + std::to_string(r.line); };
  if (Status s = io::applyOrderPolicy(f.records, policy, "csv_log: ", at, ref, &order); !s) {
    return s;
  }
  if (first_problem.empty()) first_problem = order.first_problem;
  std::vector<std::string> values(f.header.begin() + 1, f.header.end());
  f.columns = std::make_shared<const std::vector<std::string>>(std::move(values));
  stats_.malformed_skipped += malformed;
  stats_.add(order);
  if (malformed + order.dropped_unsorted + order.dropped_duplicates > 0) {
    detail::logger("csv_log")->warn(
        "csv_log: {}: dropped {} malformed, {} unsorted and {} duplicate records (first: {})",
        f.path.filename().string(), malformed, order.dropped_unsorted, order.dropped_duplicates,
        first_problem);
  }
  return Status::Ok();
}

std::vector<std::string> CsvLogReader::sensors() const {
  std::vector<std::string> out;
  for (const auto& f : files_) out.push_back(f.id);
  return out;
}

std::vector<std::string> CsvLogReader::columns(const std::string& sensor) const {
  const auto position = streamIndex().sensorPosition(sensor);
  return position ? *files_[*position].columns : std::vector<std::string>{};
}

core::Element CsvLogReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  const SensorFile& f = files_[entry.sensor];
  const Record& r = f.records[entry.record];
  core::Element e;
  e.location.path = f.path.string();
  e.location.byte_offset = r.offset;
  e.location.line = r.line;
  e.location.index = entry.record;
  return e;
}

Result<std::shared_ptr<const core::RawData>> CsvLogReader::loadRaw(const core::Element& element) {
  const auto position = streamIndex().sensorPosition(element.sensor);
  SensorFile* f = position ? &files_[*position] : nullptr;  // files_ is in index order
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
  const std::uint64_t line =
      element.location.line == core::ElementLocation::kUnset ? 0 : element.location.line;
  if (Status s = parseRecord(text, f->path, line, f->header, f->time_in_ns, &stamp, &values); !s) {
    return Status::Error("csv_log: " + s.message() + " (file changed since it was opened?)");
  }
  if (stamp != element.stamp) {
    return Status::Error("csv_log: " + where(f->path, line) + "stamp " + stamp.toString() +
                         " differs from the indexed " + element.stamp.toString() +
                         " (file changed since it was opened?)");
  }
  return std::shared_ptr<const core::RawData>(
      std::make_shared<io::NumericRecord>(f->columns, std::move(values)));
}

namespace {

// The reader's parameters (docs/plugins/csv_log.md).
Result<CsvLogOptions> csvLogOptionsFrom(const core::ParameterMap& p) {
  CsvLogOptions o;
  if (Status s = detail::readDatasetParams(p, {"sensors"}, &o.folder, &o.error_policy); !s)
    return s;
  auto sensors = p.getString("sensors", "");
  if (!sensors.ok()) return sensors.status();
  o.sensors = io::splitList(*sensors);
  return o;
}

}  // namespace

Status registerCsvLogReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "csv_log", detail::readerFactory(&csvLogOptionsFrom, &CsvLogReader::open));
}

}  // namespace omnimapper::plugins
