// MergedDatasetReader: several datasets read as one (`run --dataset A
// --dataset B`, `datasets:` in the config), e.g. EuRoC's IMU with GNSS fixes
// derived from its ground truth in a csv_log folder.
//
// When made, it reads every child's element stream once without raw data
// (stamps, sensors and locations only) and merges them into one StreamIndex
// (StreamIndex::merge: by stamp; equal stamps by sensor position, i.e. the
// child order then the child's sensor order, then record). The base class
// then applies mode, window, laziness and the memory budget to the merged
// stream as for any indexed reader; raw data is loaded from the child that
// owns the sensor (DatasetReader::load with the child's element).
//
// Element ids are positions in the merged stream (unique across children).
// Sensors: the union; a sensor id in two children is an error naming both.
// Extrinsics and skipped-input counts: the union (sensors are unique).
// Ground truth: the first child that has one.
//
// Memory: one Element (without raw data) per element of every child, kept
// for the run. Not thread-safe (as every reader).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"

namespace omnimapper::core {

class MergedDatasetReader : public DatasetReader {
 public:
  /// `names` label the children in errors (e.g. "datasets[1] (csv_log)");
  /// same size as `children`, which must be non-null and not yet read.
  /// Errors: no child, a duplicate sensor id, a child's read error.
  static Result<std::unique_ptr<MergedDatasetReader>> create(
      std::vector<std::unique_ptr<DatasetReader>> children, std::vector<std::string> names);

  std::vector<std::string> sensors() const override { return streamIndex().sensors(); }
  std::map<std::string, Pose3> sensorExtrinsics() const override;
  std::optional<std::filesystem::path> groundTruthPath() const override;
  std::optional<Trajectory> groundTruth() const override;
  std::map<std::string, std::size_t> skippedInput() const override;

  std::size_t numChildren() const { return children_.size(); }

 protected:
  Element indexedElement(const StreamIndex::Entry& entry) const override;
  Result<std::shared_ptr<const RawData>> loadRaw(const Element& element) override;

 private:
  MergedDatasetReader() = default;

  std::vector<std::unique_ptr<DatasetReader>> children_;
  std::vector<std::string> names_;
  std::vector<std::size_t> child_of_sensor_;    ///< by merged sensor position
  std::vector<std::vector<Element>> elements_;  ///< by merged sensor position, record order
};

}  // namespace omnimapper::core
