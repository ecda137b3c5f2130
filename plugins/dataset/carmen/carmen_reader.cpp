#include "omnimapper/plugins/carmen_reader.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "omnimapper/io/line_source.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

constexpr double kDefaultMaxRange = 80.0;
// odometry_repeats: drop. A step into a run of repeats above the first pair
// is a motion (a robot at rest repeats its reading); the step out of it must
// be a jump, above the second pair (m, rad): a stale run ends with the motion
// the odometry made meanwhile (raw MIT CSAIL: 0.47-0.95 m or 8-86 deg after 4
// scans), while slow motion with coarse encoders repeats a reading and then
// moves one tick (raw Intel: 1-2 mm, 0.35 deg), which is no staleness.
constexpr double kRestTranslation = 0.005;
constexpr double kRestRotation = 0.2 * M_PI / 180.0;
constexpr double kJumpTranslation = 0.05;
constexpr double kJumpRotation = 3.0 * M_PI / 180.0;

// The stream id of a laser message's scan (its odometry pose, when it has
// one, goes to "<id>_odom").
std::string laserStream(const io::CarmenMessage& m) {
  switch (m.type) {
    case io::CarmenMessage::Type::kFrontLaser:
      return "flaser";
    case io::CarmenMessage::Type::kRearLaser:
      return "rlaser";
    case io::CarmenMessage::Type::kRawLaser:
      return "rawlaser" + std::to_string(m.raw_laser_id);
    default:
      return "robotlaser1";
  }
}

bool isOdomStream(const std::string& id) {
  return id == "odom" || (id.size() > 5 && id.compare(id.size() - 5, 5, "_odom") == 0);
}

// PARAM robot_front_laser_max, when the log sets it (the first occurrence).
std::optional<double> frontLaserMaxFromParams(const std::string& text) {
  static const std::string kKey = "PARAM robot_front_laser_max ";
  std::size_t at = text.rfind(kKey, 0) == 0 ? 0 : text.find("\n" + kKey);
  if (at == std::string::npos) return std::nullopt;
  at += (text[at] == '\n' ? 1 : 0) + kKey.size();
  char* end = nullptr;
  const double v = std::strtod(text.c_str() + at, &end);
  if (end == text.c_str() + at || !(v > 0.0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

Status CarmenReaderOptions::validate() const {
  if (file.empty()) return Status::Error("carmen: no log file given (path)");
  if (!(fallback_period_s > 0.0) || !std::isfinite(fallback_period_s)) {
    return Status::Error("carmen: fallback_period_s must be a positive number of seconds");
  }
  if (!(geometry.fov_rad > 0.0) || geometry.fov_rad > 2.0 * M_PI + 1e-9) {
    return Status::Error("carmen: fov must be in (0, 360] degrees");
  }
  if (!(geometry.angle_increment_rad >= 0.0) || !std::isfinite(geometry.start_angle_rad)) {
    return Status::Error("carmen: angle_increment must be >= 0 and start_angle finite");
  }
  if (!(max_odom_jump_m >= 0.0) || !std::isfinite(max_odom_jump_m)) {
    return Status::Error("carmen: max_odom_jump must be >= 0 m (0: no check)");
  }
  if (!(geometry.min_range_m >= 0.0) || !std::isfinite(geometry.max_range_m)) {
    return Status::Error("carmen: min_range must be >= 0 and max_range finite");
  }
  if (geometry.max_range_m > 0.0 && geometry.max_range_m <= geometry.min_range_m) {
    return Status::Error("carmen: max_range must exceed min_range");
  }
  return Status::Ok();
}

Result<std::unique_ptr<CarmenReader>> CarmenReader::open(const CarmenReaderOptions& options) {
  if (Status s = options.validate(); !s) return s;
  std::unique_ptr<CarmenReader> r(new CarmenReader());
  r->file_ = options.file;
  r->stamp_source_ = options.stamp_source;
  std::vector<Line> lines;
  if (Status s = r->loadLines(&lines); !s) return s;
  r->geometry_ = options.geometry;
  if (r->geometry_.max_range_m <= 0.0) {
    r->geometry_.max_range_m = frontLaserMaxFromParams(r->text_).value_or(kDefaultMaxRange);
  }
  r->odom_columns_ = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"x", "y", "theta", "tv", "rv", "accel"});
  r->pose_columns_ =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"x", "y", "theta"});

  std::map<std::string, Stream> streams;
  if (Status s = r->indexMessages(lines, options, &streams); !s) return s;
  if (Status s = selectSensors(options, &streams); !s) return s;
  for (auto& [id, s] : streams) {
    s.id = id;
    if (Status st = r->orderStream(options, &s); !st) return st;
  }
  for (auto& [id, s] : streams) r->streams_.push_back(std::move(s));
  r->buildStreamIndex();
  r->logDrops();
  return r;
}

// The whole log through io::LineSource (plain, gzip or bzip2), kept in text_
// with '\n' after each line, so loadRaw() can parse a message again later.
Status CarmenReader::loadLines(std::vector<Line>* lines) {
  auto source = io::LineSource::open(file_);
  if (!source.ok()) return Status::Error("carmen: " + source.error());
  return source->forEach("carmen: ", [&](const std::string& line) {
    lines->push_back({text_.size(), static_cast<std::uint32_t>(line.size()),
                      static_cast<std::uint32_t>(source->lineNumber())});
    text_ += line;
    text_ += '\n';
    return Status::Ok();
  });
}

// Pass 1: parses every line once and indexes the messages per stream. An
// odometry step above max_odom_jump_m from the last kept message of the same
// stream is a corrupt line, not motion: comparing with the last *kept* one
// drops the outlier alone, and the next good line is accepted again.
Status CarmenReader::indexMessages(const std::vector<Line>& lines,
                                   const CarmenReaderOptions& options,
                                   std::map<std::string, Stream>* streams) {
  const io::OrderPolicy policy = options.error_policy;
  const std::string name = file_.filename().string();
  struct LastOdom {
    core::Pose2 pose;
    std::uint32_t line;
  };
  std::map<std::string, LastOdom> last_odom;  // by odometry stream id
  // drop_odometry_repeats: per odometry stream, the last reading, the step
  // that led to it, and how many records at the end of the stream repeat it.
  struct Run {
    core::Pose2 reading;
    bool moved_into = false;  // the step that led to `reading` was a motion
    std::size_t repeats = 0;
  };
  std::map<std::string, Run> runs;
  const auto exceeds = [](const core::Pose2& a, const core::Pose2& b, double xy, double theta) {
    const core::Pose2 d = a.between(b);
    return d.translation().norm() > xy || std::abs(d.theta()) > theta;
  };
  // Follows the runs of repeated readings of `m`'s odometry stream. A fresh
  // reading ends a run: when the odometry moved into it and jumped out of
  // it, the run was a logger repeating a stale reading, and its records
  // leave the odometry stream (`odom_id`); their scans (the same number of
  // records at the end of `scan_id`: every laser line pushed one to each
  // since the run began) lose their odometry.
  const auto repeated = [&](const std::string& odom_id, const std::string& scan_id,
                            const io::CarmenMessage& m) {
    if (!options.drop_odometry_repeats) return;
    auto [it, first] = runs.try_emplace(odom_id, Run{m.odom, false, 0});
    if (first) return;
    Run& run = it->second;
    if (m.odom.x() == run.reading.x() && m.odom.y() == run.reading.y() &&
        m.odom.theta() == run.reading.theta()) {
      ++run.repeats;
      return;
    }
    if (run.repeats > 0 && run.moved_into &&
        exceeds(run.reading, m.odom, kJumpTranslation, kJumpRotation)) {
      std::vector<Record>& odom = (*streams)[odom_id].records;
      odom.resize(odom.size() - run.repeats);
      if (!scan_id.empty()) {
        std::vector<Record>& scans = (*streams)[scan_id].records;
        for (std::size_t k = scans.size() - run.repeats; k < scans.size(); ++k) {
          scans[k].stale_odometry = true;
        }
      }
      stats_.odometry_repeats_dropped += run.repeats;
    }
    run = Run{m.odom, exceeds(run.reading, m.odom, kRestTranslation, kRestRotation), 0};
  };
  for (const Line& l : lines) {
    const std::string_view line(text_.data() + l.offset, l.length);
    if (io::isCarmenComment(line)) continue;
    const std::string where = name + ":" + std::to_string(l.number) + ": ";
    auto m = io::parseCarmenLine(line, geometry_, where);
    if (!m.ok()) {
      if (policy == io::OrderPolicy::kFail) return Status::Error("carmen: " + m.error());
      ++stats_.malformed_skipped;
      continue;
    }
    const bool odometry = m->type == io::CarmenMessage::Type::kOdom || m->isLaser();
    if (odometry && options.max_odom_jump_m > 0.0) {
      const std::string odom_id = m->isLaser() ? laserStream(*m) + "_odom" : "odom";
      auto last = last_odom.find(odom_id);
      const double jump = last == last_odom.end()
                              ? 0.0
                              : (m->odom.translation() - last->second.pose.translation()).norm();
      if (jump > options.max_odom_jump_m) {
        if (policy == io::OrderPolicy::kFail) {
          return Status::Error(
              "carmen: " + where + m->tag + " odometry (" + core::formatNumber(m->odom.x()) + ", " +
              core::formatNumber(m->odom.y()) + ") is " + core::formatNumber(jump) +
              " m from the previous one (line " + std::to_string(last->second.line) +
              "), more than max_odom_jump (" + core::formatNumber(options.max_odom_jump_m) +
              " m); set error_policy to skip or reorder to drop such lines, or "
              "raise max_odom_jump (0: no check)");
        }
        ++stats_.odometry_jumps;
        continue;
      }
      last_odom[odom_id] = {m->odom, l.number};
    }
    const std::optional<Timestamp>& stamp =
        options.stamp_source == CarmenStampSource::kIpc ? m->ipc_stamp : m->stamp;
    if (m->hasScan() && m->ipc_stamp != m->stamp) clocks_differ_ = true;
    const Record rec{stamp.value_or(Timestamp()), l.offset, l.length, l.number};
    if (m->type == io::CarmenMessage::Type::kOdom) {
      repeated("odom", "", *m);
      (*streams)["odom"].records.push_back(rec);
    } else if (m->hasScan()) {
      const std::string id = laserStream(*m);
      if (m->isLaser()) repeated(id + "_odom", id, *m);
      (*streams)[id].records.push_back(rec);
      if (m->isLaser()) (*streams)[id + "_odom"].records.push_back(rec);
    } else {
      ++stats_.skipped_by_tag[m->tag];
    }
  }
  if (streams->empty()) {
    return Status::Error("carmen: " + file_.string() +
                         ": no ODOM, FLASER, RLASER, ROBOTLASER1 or RAWLASER1..4 message in the log");
  }
  return Status::Ok();
}

// Keeps the requested sensors only (all when none is requested).
Status CarmenReader::selectSensors(const CarmenReaderOptions& options,
                                   std::map<std::string, Stream>* streams) {
  if (options.sensors.empty()) return Status::Ok();
  std::map<std::string, Stream> kept;
  for (const std::string& id : options.sensors) {
    auto it = streams->find(id);
    if (it == streams->end()) {
      std::string have;
      for (const auto& [k, v] : *streams) have += (have.empty() ? "" : ", ") + k;
      return Status::Error("carmen: sensor '" + id + "' is not in " +
                           options.file.filename().string() + " (it has: " + have + ")");
    }
    kept.emplace(id, std::move(it->second));
  }
  *streams = std::move(kept);
  return Status::Ok();
}

// Pass 2, per stream: spread equal stamps, then the order policy. The
// "<laser>_odom" streams repeat their laser's stamps, so only the others count.
Status CarmenReader::orderStream(const CarmenReaderOptions& options, Stream* stream) {
  const std::string& id = stream->id;
  const bool counted = !isOdomStream(id) || id == "odom";
  std::vector<Record>& recs = stream->records;
  if (options.stamps == io::CarmenStampPolicy::kSpread) {
    const auto fallback_ns =
        static_cast<std::int64_t>(std::llround(options.fallback_period_s * 1e9));
    std::vector<Timestamp> stamps(recs.size());
    for (std::size_t i = 0; i < recs.size(); ++i) stamps[i] = recs[i].stamp;
    const std::size_t moved = io::spreadEqualStamps(&stamps, fallback_ns);
    if (counted) stats_.spread_stamps += moved;
    for (std::size_t i = 0; i < recs.size(); ++i) recs[i].stamp = stamps[i];
  }
  const auto by_stamp = [](const Record& a, const Record& b) { return a.stamp < b.stamp; };
  if (options.error_policy == io::OrderPolicy::kReorder &&
      !std::is_sorted(recs.begin(), recs.end(), by_stamp)) {
    std::stable_sort(recs.begin(), recs.end(), by_stamp);
    if (counted) ++stats_.reordered;
  }
  std::vector<Record> kept;
  kept.reserve(recs.size());
  for (const Record& rec : recs) {
    if (!kept.empty() && !(kept.back().stamp < rec.stamp)) {
      const bool duplicate = kept.back().stamp == rec.stamp;
      if (options.error_policy == io::OrderPolicy::kFail) {
        return Status::Error("carmen: " + file_.filename().string() + ":" +
                             std::to_string(rec.line) + ": " + id + " stamp " +
                             rec.stamp.toString() + (duplicate ? " repeats" : " is before") +
                             " the previous one (line " + std::to_string(kept.back().line) +
                             "); set error_policy to skip or reorder to accept the log");
      }
      if (counted) ++(duplicate ? stats_.dropped_duplicates : stats_.dropped_unsorted);
      continue;
    }
    kept.push_back(rec);
  }
  recs = std::move(kept);
  return Status::Ok();
}

// Merge: time order; equal stamps in file order, odometry before the scan.
void CarmenReader::buildStreamIndex() {
  struct Ref {
    core::StreamIndex::Entry entry;
    std::uint32_t line;
    bool scan;
  };
  std::vector<Ref> refs;
  std::vector<std::string> ids;
  for (std::uint32_t k = 0; k < streams_.size(); ++k) {
    const Stream& s = streams_[k];
    ids.push_back(s.id);
    for (std::uint32_t i = 0; i < s.records.size(); ++i) {
      refs.push_back({{s.records[i].stamp, k, i}, s.records[i].line, !isOdomStream(s.id)});
    }
  }
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    if (a.entry.stamp != b.entry.stamp) return a.entry.stamp < b.entry.stamp;
    if (a.line != b.line) return a.line < b.line;
    return a.scan < b.scan;
  });
  std::vector<core::StreamIndex::Entry> entries;
  entries.reserve(refs.size());
  for (const Ref& ref : refs) entries.push_back(ref.entry);
  stats_.messages = entries.size();
  setStreamIndex(core::StreamIndex(std::move(ids), std::move(entries)));
}

std::map<std::string, std::size_t> CarmenReader::skippedInput() const {
  std::map<std::string, std::size_t> out;
  const std::pair<const char*, std::size_t> counts[] = {
      {"malformed", stats_.malformed_skipped},
      {"odometry jump", stats_.odometry_jumps},
      {"out of order", stats_.dropped_unsorted},
      {"duplicate stamp", stats_.dropped_duplicates}};
  for (const auto& [reason, n] : counts) {
    if (n > 0) out[reason] = n;
  }
  return out;
}

void CarmenReader::logDrops() const {
  const std::string name = file_.filename().string();
  if (stats_.malformed_skipped + stats_.odometry_jumps + stats_.dropped_unsorted +
          stats_.dropped_duplicates >
      0) {
    detail::logger("carmen")->warn(
        "{}: dropped {} malformed line(s), {} odometry jump(s), {} out-of-order and {} "
        "duplicate stamp(s) (error_policy)",
        name, stats_.malformed_skipped, stats_.odometry_jumps, stats_.dropped_unsorted,
        stats_.dropped_duplicates);
  }
  if (stats_.odometry_repeats_dropped > 0) {
    detail::logger("carmen")->info(
        "{}: left out {} stale odometry reading(s): repeats of a reading the odometry moved "
        "into and jumped out of (odometry_repeats: drop)",
        name, stats_.odometry_repeats_dropped);
  }
  if (!stats_.skipped_by_tag.empty()) {
    std::string tags;
    for (const auto& [tag, n] : stats_.skipped_by_tag) {
      tags += (tags.empty() ? "" : ", ") + tag + " " + std::to_string(n);
    }
    detail::logger("carmen")->debug("{}: skipped messages of other types: {}", name, tags);
  }
}

std::vector<std::string> CarmenReader::sensors() const {
  std::vector<std::string> out;
  for (const Stream& s : streams_) out.push_back(s.id);
  return out;
}

std::optional<std::filesystem::path> CarmenReader::groundTruthPath() const {
  std::error_code ec;
  const std::filesystem::path beside = file_.parent_path() / "ground_truth.tum";
  if (std::filesystem::is_regular_file(beside, ec)) return beside;
  // The log read as a trajectory has logger stamps (io::readTrajectory): with
  // ipc stamps on another clock (a raw Radish log) it would match no scan --
  // and a raw log's laser poses are its odometry, no reference anyway.
  if (stamp_source_ == CarmenStampSource::kIpc && clocks_differ_) return std::nullopt;
  return file_;
}

core::Element CarmenReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  const Record& r = streams_[entry.sensor].records[entry.record];
  core::Element e;
  e.location.path = file_.string();
  e.location.byte_offset = r.offset;
  e.location.line = r.line;
  e.location.index = entry.record;
  return e;
}

Result<io::CarmenMessage> CarmenReader::parseAt(const Record& r) const {
  const std::string_view line(text_.data() + r.offset, r.length);
  return io::parseCarmenLine(line, geometry_,
                             file_.filename().string() + ":" + std::to_string(r.line) + ": ");
}

Result<std::shared_ptr<const core::RawData>> CarmenReader::loadRaw(const core::Element& element) {
  const auto position = streamIndex().sensorPosition(element.sensor);
  const Stream* s = position ? &streams_[*position] : nullptr;  // streams_ is in index order
  if (s == nullptr) {
    return Status::Error("carmen: element of unknown sensor '" + element.sensor + "'");
  }
  if (element.location.index >= s->records.size() ||
      s->records[element.location.index].offset != element.location.byte_offset) {
    return Status::Error("carmen: element " + std::to_string(element.id) +
                         " does not point at a record of this reader (" +
                         element.location.toString() + ")");
  }
  auto m = parseAt(s->records[element.location.index]);
  if (!m.ok()) return Status::Error("carmen: " + m.error());
  if (s->id == "odom") {
    return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(
        odom_columns_,
        std::vector<double>{m->odom.x(), m->odom.y(), m->odom.theta(), m->tv, m->rv, m->accel}));
  }
  if (isOdomStream(s->id)) {
    return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(
        pose_columns_, std::vector<double>{m->odom.x(), m->odom.y(), m->odom.theta()}));
  }
  // A stale reading (odometry_repeats: drop) is no odometry for the scan either.
  if (s->records[element.location.index].stale_odometry) m.value().scan.odometry_pose.reset();
  return std::shared_ptr<const core::RawData>(
      std::make_shared<core::LaserScan>(std::move(m.value().scan)));
}

Status registerCarmenReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "carmen",
      [](const std::string& /*name*/,
         const core::ParameterMap& p) -> Result<std::unique_ptr<core::DatasetReader>> {
        CarmenReaderOptions o;
        if (Status s = detail::readDatasetParams(
                p,
                {"stamps", "stamp", "fallback_period_s", "max_range", "min_range", "fov_deg",
                 "start_angle_deg", "angle_increment_deg", "sensors", "max_odom_jump",
                 "odometry_repeats"},
                &o.file, &o.error_policy);
            !s)
          return s;
        auto stamps = p.getString("stamps", "spread");
        if (!stamps.ok()) return stamps.status();
        if (*stamps == "spread") {
          o.stamps = io::CarmenStampPolicy::kSpread;
        } else if (*stamps == "keep") {
          o.stamps = io::CarmenStampPolicy::kKeep;
        } else {
          return Status::Error(p.describeKey("stamps") + ": '" + *stamps +
                               "', expected spread or keep");
        }
        constexpr double kDeg = M_PI / 180.0;
        struct Number {
          const char* key;
          double* target;
          double fallback;
          double scale;
        };
        const Number numbers[] = {
            {"fallback_period_s", &o.fallback_period_s, 0.1, 1.0},
            {"max_range", &o.geometry.max_range_m, 0.0, 1.0},
            {"min_range", &o.geometry.min_range_m, 0.0, 1.0},
            {"fov_deg", &o.geometry.fov_rad, 180.0, kDeg},
            {"start_angle_deg", &o.geometry.start_angle_rad, -90.0, kDeg},
            {"angle_increment_deg", &o.geometry.angle_increment_rad, 0.0, kDeg},
            {"max_odom_jump", &o.max_odom_jump_m, 10.0, 1.0}};
        for (const Number& n : numbers) {
          auto v = p.getDouble(n.key, n.fallback);
          if (!v.ok()) return v.status();
          *n.target = *v * n.scale;
        }
        auto stamp = p.getString("stamp", "ipc");
        if (!stamp.ok()) return stamp.status();
        if (*stamp == "ipc") {
          o.stamp_source = CarmenStampSource::kIpc;
        } else if (*stamp == "logger") {
          o.stamp_source = CarmenStampSource::kLogger;
        } else {
          return Status::Error(p.describeKey("stamp") + ": '" + *stamp +
                               "', expected ipc or logger");
        }
        auto repeats = p.getString("odometry_repeats", "keep");
        if (!repeats.ok()) return repeats.status();
        if (*repeats == "keep" || *repeats == "drop") {
          o.drop_odometry_repeats = *repeats == "drop";
        } else {
          return Status::Error(p.describeKey("odometry_repeats") + ": '" + *repeats +
                               "', expected keep or drop");
        }
        auto sensors = p.getString("sensors", "");
        if (!sensors.ok()) return sensors.status();
        o.sensors = detail::splitList(*sensors);
        auto reader = CarmenReader::open(o);
        if (!reader.ok()) return reader.status();
        return std::unique_ptr<core::DatasetReader>(std::move(reader).value());
      });
}

}  // namespace omnimapper::plugins
