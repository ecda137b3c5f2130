// CsvLogReader ("csv_log"): a DatasetReader over a folder holding one CSV
// file per sensor, e.g.
//   odometry.csv   t,x,y,theta
//   gps.csv        t,x,y
// The file stem is the sensor id. The first non-empty line of each file is a
// header naming the columns (a leading '#' is allowed); the first column is
// the time, "t" / "time" / "timestamp" in seconds (parsed exactly to the
// nanosecond) or "t_ns" / "stamp_ns" in integer nanoseconds. Every other
// column is a finite number. Empty lines and lines starting with '#' after
// the header are ignored.
//
// Elements: all files merged in time order (equal stamps: by sensor id, then
// file order); ids are the merged position, so next() and next(sensor) give
// an element the same id. The raw data is an io::NumericRecord (the columns
// after the time). Stream and time-window modes, laziness and the memory
// budget are the DatasetReader base's.
//
// Files are read through io::LineSource (a UTF-8 BOM is skipped, a NUL byte
// is an error); they must be plain text, since lazy loading seeks into them.
//
// Lazy loading: opening the reader indexes every file (stamp, byte offset and
// line of each record, 24 bytes per record) and keeps no values; the raw data
// of an element is parsed from its location (file + byte offset) when it is
// handed out (eager) or on load() (lazy), and checked against the indexed
// stamp so a file changed since opening is an error, not wrong data.
//
// Input errors name "<file>:<line>: ..." and are reported when the reader is
// opened. The error policy (io::OrderPolicy) decides:
//   fail     (default) a malformed line, an unsorted or a duplicate stamp is an error;
//   skip     malformed lines and records not after the previous kept stamp are dropped;
//   reorder  malformed lines are dropped, records sorted by stamp (stable),
//            later duplicates dropped.
// Dropped records are counted (stats()) and logged once per file.
//
// Ground truth: a file ground_truth.tum in the folder (as
// scripts/make_example_data.py writes) is the dataset's reference trajectory
// (groundTruthPath()); it is not a sensor, only *.csv files are.
//
// Not thread-safe (one run-loop thread); load() is not for worker threads.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/io/order_policy.h"

namespace omnimapper::plugins {

struct CsvLogOptions {
  /// The folder with the <sensor>.csv files.
  std::filesystem::path folder;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  /// Only these sensors (each <id>.csv must exist); empty: every *.csv file.
  std::vector<std::string> sensors;
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct CsvLogStats : io::RecordDropCounts {
  std::size_t records = 0;  ///< records kept, all files
};

class CsvLogReader : public core::DatasetReader {
 public:
  /// Indexes the files. Error for a missing folder, a folder without CSV
  /// files, a requested sensor without its file, a bad header, or (policy
  /// fail) the first bad record, naming file and line.
  static core::Result<std::unique_ptr<CsvLogReader>> open(const CsvLogOptions& options);

  std::vector<std::string> sensors() const override;  ///< sorted
  /// <folder>/ground_truth.tum when that file exists (checked when opened), else nullopt.
  std::optional<std::filesystem::path> groundTruthPath() const override { return ground_truth_; }

  const CsvLogStats& stats() const { return stats_; }
  /// The value columns of a sensor's file (time column excluded); empty for unknown sensors.
  std::vector<std::string> columns(const std::string& sensor) const;

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  using Record = io::LineRecord;
  struct SensorFile {
    std::string id;
    std::filesystem::path path;
    bool time_in_ns = false;
    std::vector<std::string> header;  ///< all columns, the time first
    io::NumericRecord::Columns columns;
    std::vector<Record> records;
    std::ifstream stream;  ///< opened on the first load
  };

  CsvLogReader() = default;
  core::Status index(SensorFile& file, io::OrderPolicy policy);
  core::Status readRecords(SensorFile& file, io::OrderPolicy policy, std::size_t* malformed,
                           std::string* first_problem);

  std::vector<SensorFile> files_;  ///< sorted by id
  CsvLogStats stats_;
  std::optional<std::filesystem::path> ground_truth_;
};

/// Registers "csv_log" as a dataset reader. Parameters: path (folder,
/// required), error_policy (fail | skip | reorder, default fail), sensors
/// (comma-separated ids, default all files). Error when already registered.
core::Status registerCsvLogReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
