// CarmenReader ("carmen"): a DatasetReader over one CARMEN log (.clf / .log;
// plain, gzip or bzip2 such as .clf.bz2 or .log.gz, told apart by content and
// read through io::LineSource), the format of the Radish / Freiburg 2D laser
// data sets. See docs/plugins/carmen.md.
//
// Sensors (only those present in the log are listed by sensors()):
//   odom              ODOM messages: io::NumericRecord x, y, theta, tv, rv, accel
//                     (m, rad, m/s, rad/s, m/s^2), the odometry frame
//   flaser            FLASER (front laser): core::LaserScan, laser frame, with the
//                     logged laser and odometry poses
//   flaser_odom       the odometry pose stored in each FLASER line: NumericRecord
//                     x, y, theta -- an odometry source exactly at the scan times
//   rlaser, rlaser_odom            the same for RLASER (rear laser)
//   robotlaser1, robotlaser1_odom  the same for ROBOTLASER1 (its own beam geometry)
//   rawlaser1..rawlaser4           RAWLASERn: core::LaserScan with its own beam
//                     geometry and no pose (no _odom stream: use `odom`)
// Every other message type (NEFF, SYNC, TRUEPOS, PARAM, ...) is skipped and
// counted per tag (stats().skipped_by_tag). PARAM robot_front_laser_max sets
// the FLASER max range unless the max_range option is given.
//
// Stamps: each message's ipc_timestamp by default (CarmenStampSource::kIpc,
// the clock of the published Radish relations), or its logger_timestamp (the
// last field, as io::readTrajectory reads a log) with kLogger. The two differ
// by a constant in most logs (70.18 s in raw ACES, 976052857 s in raw Intel)
// and are equal in the corrected logs. Some logs print stamps with 6 significant digits
// (MIT CSAIL: every message shares a handful of stamps); with the default
// CarmenStampPolicy::kSpread each sensor's runs of equal stamps are spread
// over the gap to the next distinct stamp (io::spreadEqualStamps, the same
// rule io::readTrajectory applies, so a log read as ground truth and as a
// dataset gets the same laser stamps). Then the order policy applies per
// sensor: fail (default: a stamp not after the previous one of the same
// sensor is an error naming the line), skip, or reorder. Malformed lines fail
// under fail and are dropped and counted under skip/reorder.
//
// Loading: the (decompressed) log is held in memory for the reader's
// lifetime (a few MB for the usual logs) and every message is parsed once at
// open to validate and index it; raw data is re-parsed from its line on
// demand, so lazy mode keeps only the index (about 40 bytes per message)
// besides the text. Not thread-safe; one run-loop thread owns the reader.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/carmen_log.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins {

/// Which of a CARMEN line's two stamps is the message time.
enum class CarmenStampSource {
  kIpc,     ///< ipc_timestamp (third field from the end), the default
  kLogger,  ///< logger_timestamp (the last field)
};

struct CarmenReaderOptions {
  std::filesystem::path file;
  CarmenStampSource stamp_source = CarmenStampSource::kIpc;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  io::CarmenStampPolicy stamps = io::CarmenStampPolicy::kSpread;
  /// kSpread: step for a run of equal stamps with no later distinct stamp, s (> 0).
  double fallback_period_s = 0.1;
  /// FLASER/RLASER beam geometry. max_range_m <= 0 means "from the log's
  /// PARAM robot_front_laser_max, else 80 m".
  io::CarmenLaserGeometry geometry{M_PI, -M_PI / 2.0, 0.0, 0.0, 0.0};
  /// Only these sensors (each must be in the log); empty: all present.
  std::vector<std::string> sensors;
  /// Largest plausible odometry step between two consecutive messages of one
  /// stream (ODOM, or the odometry of one laser), metres; 0 = no check. A
  /// larger step is an implausible jump (a corrupt field): an error naming
  /// file:line under error_policy fail, else the line is dropped and counted
  /// (odometry_jumps). It keeps one bad number from stretching every map and
  /// search grid over kilometres.
  double max_odom_jump_m = 10.0;
  /// false (default): every odometry reading is an element. true: a run of
  /// readings equal bit for bit to the one before them, with a motion (above
  /// 5 mm or 0.2 deg) into the run and a jump (above 5 cm or 3 deg) out of
  /// it, is stale and left out of
  /// its stream (ODOM, or one laser's _odom), and those laser scans get no
  /// odometry_pose (counted in odometry_repeats_dropped). Loggers repeat the
  /// last odometry when none arrived (raw MIT CSAIL: frozen for up to 1 s
  /// while the robot turns 40 deg), and a repeat claims a standstill the
  /// robot did not make; the odometry plugin then interpolates between the
  /// fresh readings. A robot at rest (no motion into its repeats) keeps its
  /// readings, as does slow motion with coarse encoders (one tick out of a
  /// repeat is no jump).
  bool drop_odometry_repeats = false;

  core::Status validate() const;
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct CarmenReaderStats : io::RecordDropCounts {
  std::size_t messages = 0;                           ///< elements indexed (all sensors)
  std::map<std::string, std::size_t> skipped_by_tag;  ///< messages of other types
  std::size_t odometry_jumps = 0;  ///< lines dropped for a jump above max_odom_jump_m
  std::size_t spread_stamps = 0;   ///< stamps moved by kSpread
  std::size_t odometry_repeats_dropped = 0;  ///< drop_odometry_repeats: readings left out
};

class CarmenReader : public core::DatasetReader {
 public:
  /// Reads and indexes the log. Errors name "<file>:<line>: ..." (policy fail)
  /// or the file (missing, unreadable, no odometry or laser message at all).
  static core::Result<std::unique_ptr<CarmenReader>> open(const CarmenReaderOptions& options);

  std::vector<std::string> sensors() const override;
  const CarmenReaderStats& stats() const { return stats_; }
  /// Lines dropped by the error policy: malformed, odometry jump, out of
  /// order, duplicate stamp (for the run summary).
  std::map<std::string, std::size_t> skippedInput() const override;
  /// The FLASER/RLASER geometry in use (max range resolved).
  const io::CarmenLaserGeometry& geometry() const { return geometry_; }
  /// `ground_truth.tum` beside the log when there is one (the simulator
  /// writes it), else the log itself: the laser poses of the Radish
  /// "corrected" logs are their reference trajectory (io::readTrajectory
  /// reads a CARMEN log) -- except under ipc stamps when the log's ipc and
  /// logger clocks differ (the raw logs): then none.
  std::optional<std::filesystem::path> groundTruthPath() const override;

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct Record {
    core::Timestamp stamp;
    std::uint64_t offset = 0;  ///< into text_
    std::uint32_t length = 0;
    std::uint32_t line = 0;
    bool stale_odometry = false;  ///< a scan whose odometry was left out (odometry_repeats)
  };
  struct Stream {
    std::string id;
    std::vector<Record> records;
  };
  struct Line {
    std::uint64_t offset = 0;  ///< into text_
    std::uint32_t length = 0;
    std::uint32_t number = 0;
  };

  CarmenReader() = default;
  core::Status loadLines(std::vector<Line>* lines);
  core::Status indexMessages(const std::vector<Line>& lines, const CarmenReaderOptions& options,
                             std::map<std::string, Stream>* streams);
  static core::Status selectSensors(const CarmenReaderOptions& options,
                                    std::map<std::string, Stream>* streams);
  core::Status orderStream(const CarmenReaderOptions& options, Stream* stream);
  void buildStreamIndex();
  void logDrops() const;
  core::Result<io::CarmenMessage> parseAt(const Record& r) const;

  std::filesystem::path file_;
  std::string text_;
  io::CarmenLaserGeometry geometry_;
  std::vector<Stream> streams_;  ///< sorted by id, the stream index's sensor order
  CarmenReaderStats stats_;
  CarmenStampSource stamp_source_ = CarmenStampSource::kIpc;
  bool clocks_differ_ = false;  ///< some laser line has ipc != logger stamp
  io::NumericRecord::Columns odom_columns_, pose_columns_;
};

/// Registers "carmen" as a dataset reader. Parameters (docs/plugins/carmen.md):
/// path, error_policy, stamp (ipc | logger), stamps (spread | keep), fallback_period_s, max_range,
/// min_range, fov_deg, start_angle_deg, angle_increment_deg, sensors, max_odom_jump,
/// odometry_repeats (keep | drop).
core::Status registerCarmenReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
