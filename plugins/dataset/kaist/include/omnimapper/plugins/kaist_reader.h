// KaistReader ("kaist"): a DatasetReader over one sequence of the KAIST Urban
// dataset (Jeong et al., IJRR 2019), laid out as described in
// shared/data/kaist/FORMAT.md and docs/plugins/kaist.md:
//   <seq>/sensor_data/data_stamp.csv   stamp,sensor_name (the master event list)
//   <seq>/sensor_data/<sensor>.csv     headerless, stamp (int64 ns) first
//   <seq>/sensor_data/VLP_left/<stamp>.bin, VLP_right/<stamp>.bin
//   <seq>/calibration/EncoderParameter.txt, Vehicle2*.txt
//   <seq>/global_pose.csv              ground truth (groundTruthPath())
//
// Sensors and payloads (Element::raw):
//   encoder         io::NumericRecord x, y, theta (m, m, rad: planar wheel
//                   odometry in the odometry frame, integrated exactly on
//                   circular arcs from the cumulative ticks and
//                   EncoderParameter.txt; origin = the first encoder row),
//                   left_count, right_count (raw cumulative ticks)
//   imu             core::ImuSample from xsens_imu.csv: orientation always;
//                   angular velocity and acceleration in the 17-column version
//   fog             io::NumericRecord d_roll, d_pitch, d_yaw (rad increments)
//   altimeter       io::NumericRecord altitude (m)
//   gps, vrs_gps    io::NumericRecord x, y, z (m, local ENU: x east, y north,
//                   z up, see KaistOptions::enu_origin), sigma_x, sigma_y,
//                   sigma_z (m), latitude, longitude (deg), altitude (m);
//                   vrs_gps adds fix_state, number_of_sat, utm_x, utm_y
//   velodyne_left,  core::PointCloud (sensor frame, m; intensity) from
//   velodyne_right  VLP_*/<stamp>.bin; indexed from VLP_*_stamp.csv
// These column names are the ones the "odometry" and "gps" plugins read.
//
// Order: data_stamp.csv drives it. Each event must match a row of the
// sensor's file with the same stamp; events of sensors not read (not
// requested, file absent, or not supported: sick_*, stereo) are ignored and
// counted. Element ids are the position in the merged event list, identical
// for next() and next(sensor).
//
// Laziness: open() indexes every file it reads (stamp, byte offset, line:
// 24 bytes a row; the encoder adds its integrated pose, 24 more) and
// validates every row; raw data is parsed again from the element's location
// when handed out (eager) or on load() (lazy), and checked against the
// indexed stamp. Point clouds are read only then; a missing .bin or a size
// that is not a multiple of 16 bytes is a load() error naming the file.
//
// Errors name "<file>:<line>: <what was expected>". The policy
// (io::OrderPolicy, as csv_log):
//   fail     (default) a malformed row, an unsorted or duplicate stamp, or a
//            data_stamp event without its row is an error;
//   skip     such rows/events are dropped (counted in stats(), logged once a file);
//   reorder  malformed rows dropped, rows sorted by stamp, later duplicates dropped.
// Calibration errors (a missing R:/T: line, a matrix that is not a rotation
// within 1e-3, a missing EncoderParameter.txt key) are always errors.
//
// Not thread-safe (the run loop owns it); load() is not for worker threads.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/math/geodetic.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins {

/// The sensor ids the reader provides, in this order.
const std::vector<std::string>& kaistSensorIds();

struct KaistOptions {
  /// The sequence folder (the one holding sensor_data/ and calibration/).
  std::filesystem::path folder;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  /// Only these sensors (each one's files must exist); empty: every
  /// supported sensor whose file exists.
  std::vector<std::string> sensors;
  /// Origin of the local ENU frame of gps/vrs_gps (WGS84 degrees, metres);
  /// nullopt: the earliest fix of the GPS files read.
  std::optional<core::Geodetic> enu_origin;
  /// Drop vrs_gps rows whose fix_state is not 4 (RTK fixed); their
  /// data_stamp events are skipped and counted (vrs_not_fixed).
  bool vrs_fix_only = false;
};

/// EncoderParameter.txt.
struct KaistEncoderParameters {
  double resolution = 0.0;           ///< ticks per wheel revolution
  double left_wheel_diameter = 0.0;  ///< m
  double right_wheel_diameter = 0.0;
  double wheel_base = 0.0;  ///< m, distance between the wheels
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct KaistStats : io::RecordDropCounts {
  std::size_t elements = 0;        ///< events kept (the element count)
  std::size_t missing_rows = 0;    ///< events without their row (skip/reorder)
  std::size_t ignored_events = 0;  ///< events of sensors not read
  std::size_t vrs_not_fixed = 0;   ///< vrs_gps events dropped by vrs_fix_only
  std::size_t unlisted_rows = 0;   ///< rows no data_stamp event names (not yielded)
};

class KaistReader : public core::DatasetReader {
 public:
  /// Indexes the sequence. Errors: missing folder or data_stamp.csv, a
  /// requested sensor without its file, bad calibration, and (policy fail)
  /// the first bad row or event, naming file and line.
  static core::Result<std::unique_ptr<KaistReader>> open(const KaistOptions& options);
  /// Options from reader parameters (path, error_policy, sensors,
  /// enu_origin, vrs_fix_only; docs/plugins/kaist.md).
  static core::Result<KaistOptions> optionsFrom(const core::ParameterMap& params);

  std::vector<std::string> sensors() const override;  ///< in kaistSensorIds() order
  /// T_base_sensor (base = the vehicle frame) of each sensor read whose
  /// calibration/Vehicle2*.txt exists: velodyne_left (Vehicle2LeftVLP),
  /// velodyne_right (Vehicle2RightVLP), imu (Vehicle2IMU), fog (Vehicle2FOG),
  /// gps (Vehicle2GPS), vrs_gps (Vehicle2VRS). Read at open().
  std::map<std::string, core::Pose3> sensorExtrinsics() const override { return extrinsics_; }
  /// <seq>/global_pose.csv when it exists (io::TrajectoryFormat::kKaist).
  std::optional<std::filesystem::path> groundTruthPath() const override;

  const KaistStats& stats() const { return stats_; }
  /// The ENU origin in use (nullopt when no GPS sensor is read).
  const std::optional<core::Geodetic>& enuOrigin() const { return enu_origin_; }
  /// The encoder calibration (nullopt when the encoder is not read).
  const std::optional<KaistEncoderParameters>& encoderParameters() const { return encoder_; }

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  enum class Kind { kEncoder, kImu, kFog, kAltimeter, kGps, kVrs, kVelodyne };
  using Row = io::LineRecord;
  struct Sensor {
    std::string id;
    Kind kind = Kind::kEncoder;
    std::filesystem::path file;        ///< the CSV (VLP_*_stamp.csv for clouds)
    std::filesystem::path bin_folder;  ///< VLP_left/ (clouds only)
    std::size_t columns = 0;           ///< fields per row (imu: 8 or 17, from the first row)
    io::NumericRecord::Columns names;  ///< payload columns (numeric sensors)
    std::vector<Row> rows;
    std::vector<core::Timestamp> filtered;     ///< vrs rows dropped by vrs_fix_only, sorted
    std::vector<std::array<double, 3>> poses;  ///< encoder: x, y, theta per row
    std::ifstream stream;                      ///< opened on the first load
  };

  KaistReader() = default;
  core::Status readCalibration(const std::filesystem::path& calib);
  static core::Geodetic firstFixOf(const Sensor& s);
  static void describeSensor(const std::string& id, io::NumericRecord::Columns* names, Kind* kind);
  core::Status indexSensor(Sensor& s, const KaistOptions& options);
  core::Status readRows(Sensor& s, const KaistOptions& options, std::size_t* malformed,
                        std::string* first_problem);
  core::Status integrateEncoder(Sensor& s);
  core::Status indexEvents(const std::filesystem::path& file, io::OrderPolicy policy);
  core::Result<std::shared_ptr<const core::RawData>> parsePayload(Sensor& s, std::size_t row,
                                                                  const std::string& text,
                                                                  std::uint64_t line) const;

  std::filesystem::path folder_;
  std::vector<Sensor> sensors_;  ///< kaistSensorIds() order
  std::map<std::string, core::Pose3> extrinsics_;
  std::optional<KaistEncoderParameters> encoder_;
  std::optional<core::Geodetic> enu_origin_;
  std::optional<core::LocalEnu> enu_;
  KaistStats stats_;
};

/// Parses calibration/EncoderParameter.txt ("Encoder resolution: 4096",
/// "Encoder left wheel diameter: 0.62", ..., "Encoder wheel base: 1.52").
/// Error naming the file and the missing or non-positive key.
core::Result<KaistEncoderParameters> readKaistEncoderParameters(const std::filesystem::path& file);
/// Parses a calibration/Vehicle2*.txt file ("R: 9 numbers", "T: 3 numbers",
/// p_vehicle = R p_sensor + T) as T_vehicle_sensor. R within 1e-3 of a
/// rotation is re-orthonormalised (nearest rotation); otherwise an error
/// naming the file.
core::Result<core::Pose3> readKaistExtrinsic(const std::filesystem::path& file);

/// Registers "kaist" as a dataset reader. Error when already registered.
core::Status registerKaistReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
