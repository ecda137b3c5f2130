#include "omnimapper/plugins/carmen_reader.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "omnimapper/io/text_file.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Result;
using core::Status;
using core::Timestamp;

namespace {

constexpr double kDefaultMaxRange = 80.0;

// The stream ids each laser message feeds: the scan and its odometry pose.
const char* laserStream(io::CarmenMessage::Type t) {
  switch (t) {
    case io::CarmenMessage::Type::kFrontLaser:
      return "flaser";
    case io::CarmenMessage::Type::kRearLaser:
      return "rlaser";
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
  auto text = io::readWholeFile(options.file);
  if (!text.ok()) return Status::Error("carmen: " + text.error());

  std::unique_ptr<CarmenReader> r(new CarmenReader());
  r->file_ = options.file;
  r->text_ = std::move(text).value();
  r->geometry_ = options.geometry;
  if (r->geometry_.max_range_m <= 0.0) {
    r->geometry_.max_range_m = frontLaserMaxFromParams(r->text_).value_or(kDefaultMaxRange);
  }
  r->odom_columns_ = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"x", "y", "theta", "tv", "rv", "accel"});
  r->pose_columns_ =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"x", "y", "theta"});
  const std::string name = options.file.filename().string();

  // Pass 1: parse every line once; index the messages per stream.
  std::map<std::string, Stream> streams;
  std::size_t offset = 0;
  std::uint32_t line_no = 0;
  const std::string& t = r->text_;
  while (offset < t.size()) {
    std::size_t end = t.find('\n', offset);
    if (end == std::string::npos) end = t.size();
    ++line_no;
    const std::string_view line(t.data() + offset, end - offset);
    const std::size_t line_offset = offset;
    offset = end + 1;
    if (io::isCarmenComment(line)) continue;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    auto m = io::parseCarmenLine(line, r->geometry_, where);
    if (!m.ok()) {
      if (options.error_policy == io::OrderPolicy::kFail) return Status::Error("carmen: " + m.error());
      ++r->stats_.malformed_skipped;
      continue;
    }
    const Record rec{m->stamp.value_or(Timestamp()), line_offset,
                     static_cast<std::uint32_t>(line.size()), line_no};
    if (m->type == io::CarmenMessage::Type::kOdom) {
      streams["odom"].records.push_back(rec);
    } else if (m->isLaser()) {
      const std::string id = laserStream(m->type);
      streams[id].records.push_back(rec);
      streams[id + "_odom"].records.push_back(rec);
    } else {
      ++r->stats_.skipped_by_tag[m->tag];
    }
  }
  if (streams.empty()) {
    return Status::Error("carmen: " + options.file.string() +
                         ": no ODOM, FLASER, RLASER or ROBOTLASER1 message in the log");
  }

  // Requested sensors.
  if (!options.sensors.empty()) {
    std::map<std::string, Stream> kept;
    for (const std::string& id : options.sensors) {
      auto it = streams.find(id);
      if (it == streams.end()) {
        std::string have;
        for (const auto& [k, v] : streams) have += (have.empty() ? "" : ", ") + k;
        return Status::Error("carmen: sensor '" + id + "' is not in " + name + " (it has: " +
                             have + ")");
      }
      kept.emplace(id, std::move(it->second));
    }
    streams = std::move(kept);
  }

  // Pass 2, per stream: spread equal stamps, then the order policy.
  const auto fallback_ns =
      static_cast<std::int64_t>(std::llround(options.fallback_period_s * 1e9));
  for (auto& [id, s] : streams) {
    s.id = id;
    std::vector<Record>& recs = s.records;
    if (options.stamps == io::CarmenStampPolicy::kSpread) {
      std::vector<Timestamp> stamps(recs.size());
      for (std::size_t i = 0; i < recs.size(); ++i) stamps[i] = recs[i].stamp;
      const std::size_t moved = io::spreadEqualStamps(&stamps, fallback_ns);
      if (!isOdomStream(id) || id == "odom") r->stats_.spread_stamps += moved;
      for (std::size_t i = 0; i < recs.size(); ++i) recs[i].stamp = stamps[i];
    }
    std::vector<Record> kept;
    kept.reserve(recs.size());
    if (options.error_policy == io::OrderPolicy::kReorder) {
      const bool sorted = std::is_sorted(recs.begin(), recs.end(), [](const Record& a, const Record& b) {
        return a.stamp < b.stamp;
      });
      if (!sorted) {
        std::stable_sort(recs.begin(), recs.end(),
                         [](const Record& a, const Record& b) { return a.stamp < b.stamp; });
        if (!isOdomStream(id) || id == "odom") ++r->stats_.reordered;
      }
    }
    for (const Record& rec : recs) {
      if (!kept.empty() && !(kept.back().stamp < rec.stamp)) {
        const bool duplicate = kept.back().stamp == rec.stamp;
        if (options.error_policy == io::OrderPolicy::kFail) {
          return Status::Error(
              "carmen: " + name + ":" + std::to_string(rec.line) + ": " + id + " stamp " +
              rec.stamp.toString() + (duplicate ? " repeats" : " is before") +
              " the previous one (line " + std::to_string(kept.back().line) +
              "); set error_policy to skip or reorder to accept the log");
        }
        if (!isOdomStream(id) || id == "odom") {
          ++(duplicate ? r->stats_.dropped_duplicates : r->stats_.dropped_unsorted);
        }
        continue;
      }
      kept.push_back(rec);
    }
    recs = std::move(kept);
  }

  // Merge: time order; equal stamps in file order, odometry before the scan.
  for (auto& [id, s] : streams) r->streams_.push_back(std::move(s));
  struct Ref {
    Timestamp stamp;
    std::uint32_t line;
    bool scan;
    std::uint32_t stream, record;
  };
  std::vector<Ref> refs;
  for (std::uint32_t k = 0; k < r->streams_.size(); ++k) {
    const Stream& s = r->streams_[k];
    for (std::uint32_t i = 0; i < s.records.size(); ++i) {
      refs.push_back({s.records[i].stamp, s.records[i].line, !isOdomStream(s.id), k, i});
    }
  }
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    if (a.stamp != b.stamp) return a.stamp < b.stamp;
    if (a.line != b.line) return a.line < b.line;
    return a.scan < b.scan;
  });
  for (Stream& s : r->streams_) s.ids.resize(s.records.size());
  r->merged_.reserve(refs.size());
  for (const Ref& ref : refs) {
    r->streams_[ref.stream].ids[ref.record] = r->merged_.size();
    r->merged_.emplace_back(ref.stream, ref.record);
  }
  r->stats_.messages = r->merged_.size();

  if (r->stats_.malformed_skipped + r->stats_.dropped_unsorted + r->stats_.dropped_duplicates > 0) {
    detail::logger("carmen")->warn("{}: dropped {} malformed line(s), {} out-of-order and {} duplicate "
                           "stamp(s) (error_policy)",
                           name, r->stats_.malformed_skipped, r->stats_.dropped_unsorted,
                           r->stats_.dropped_duplicates);
  }
  if (!r->stats_.skipped_by_tag.empty()) {
    std::string tags;
    for (const auto& [tag, n] : r->stats_.skipped_by_tag) {
      tags += (tags.empty() ? "" : ", ") + tag + " " + std::to_string(n);
    }
    detail::logger("carmen")->debug("{}: skipped messages of other types: {}", name, tags);
  }
  return r;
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
  return file_;
}

core::TimeRange CarmenReader::timeSpan() const {
  if (merged_.empty()) return {};
  const auto stampOf = [&](const std::pair<std::uint32_t, std::uint32_t>& m) {
    return streams_[m.first].records[m.second].stamp;
  };
  return {stampOf(merged_.front()), stampOf(merged_.back())};
}

core::Element CarmenReader::makeElement(std::size_t stream, std::size_t record) const {
  const Stream& s = streams_[stream];
  const Record& r = s.records[record];
  core::Element e;
  e.id = s.ids[record];
  e.stamp = r.stamp;
  e.sensor = s.id;
  e.location.path = file_.string();
  e.location.byte_offset = r.offset;
  e.location.line = r.line;
  e.location.index = record;
  return e;
}

Result<std::optional<core::Element>> CarmenReader::readNext() {
  if (cursor_ >= merged_.size()) return std::optional<core::Element>();
  const auto [stream, record] = merged_[cursor_++];
  return std::optional<core::Element>(makeElement(stream, record));
}

Result<std::optional<core::Element>> CarmenReader::readNext(const std::string& sensor) {
  for (std::size_t k = 0; k < streams_.size(); ++k) {
    Stream& s = streams_[k];
    if (s.id != sensor) continue;
    if (s.cursor >= s.records.size()) return std::optional<core::Element>();
    return std::optional<core::Element>(makeElement(k, s.cursor++));
  }
  return Status::Error("carmen: unknown sensor '" + sensor + "'");
}

Result<io::CarmenMessage> CarmenReader::parseAt(const Record& r) const {
  const std::string_view line(text_.data() + r.offset, r.length);
  return io::parseCarmenLine(
      line, geometry_, file_.filename().string() + ":" + std::to_string(r.line) + ": ");
}

Result<std::shared_ptr<const core::RawData>> CarmenReader::loadRaw(const core::Element& element) {
  const Stream* s = nullptr;
  for (const Stream& candidate : streams_) {
    if (candidate.id == element.sensor) s = &candidate;
  }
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
  return std::shared_ptr<const core::RawData>(
      std::make_shared<core::LaserScan>(std::move(m.value().scan)));
}

Status registerCarmenReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "carmen",
      [](const std::string& /*name*/,
         const core::ParameterMap& p) -> Result<std::unique_ptr<core::DatasetReader>> {
        if (Status s = p.checkKnownKeys({"path", "error_policy", "stamps", "fallback_period_s",
                                         "max_range", "min_range", "fov_deg", "start_angle_deg",
                                         "angle_increment_deg", "sensors"});
            !s) {
          return s;
        }
        CarmenReaderOptions o;
        if (Status s = detail::readDatasetParams(p, &o.file, &o.error_policy); !s) return s;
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
            {"angle_increment_deg", &o.geometry.angle_increment_rad, 0.0, kDeg}};
        for (const Number& n : numbers) {
          auto v = p.getDouble(n.key, n.fallback);
          if (!v.ok()) return v.status();
          *n.target = *v * n.scale;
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
