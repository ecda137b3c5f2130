#include "omnimapper/plugins/occupancy_grid_output.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <functional>

#include "omnimapper/core/data/pose_track.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"
#include "png_writer.h"

namespace omnimapper::plugins {

namespace {

constexpr const char* kLoggerName = "plugin.occupancy_grid";

// Shortest decimal text that reads back to the same double, so the YAML's
// origin and resolution are exactly the grid's (0.05, not 0.050000000000000003).
std::string exact(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos && s != "inf" && s != "-inf" && s != "nan") {
    s += ".0";  // YAML reads "1" as an int; map_server wants a float
  }
  return s;
}

// Planar part of a pose: (x, y) and the yaw of its x axis. A laser scan is
// taken as planar, so roll and pitch of the sensor are dropped.
struct Planar {
  Eigen::Vector2d t;
  double yaw;
};
Planar planarOf(const core::Pose3& T) {
  const Eigen::Matrix3d R = T.rotationMatrix();
  return {T.translation().head<2>(), std::atan2(R(1, 0), R(0, 0))};
}

// The beams of one attached item in the world plane, appended to `out`.
// Called twice per item (extent, then insertion) so no ray list of the whole
// map is ever held: a few dense clouds would otherwise need gigabytes.
void laserRays(const core::LaserScan& scan, const core::Pose3& T_world_sensor,
               const OccupancyGridOptions& o, std::vector<GridRay>& out, std::size_t& ignored) {
  const Planar s = planarOf(T_world_sensor);
  const double clear = o.max_range > 0.0 && o.max_free_range > 0.0
                           ? std::min(o.max_free_range, o.max_range)
                           : o.max_free_range;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    // Non-finite readings (NaN, +-inf) carry no information about where the
    // beam went, and below min_range the sensor is blind: skip both.
    if (!std::isfinite(r) || r < scan.min_range) {
      ++ignored;
      continue;
    }
    const double a = s.yaw + scan.angle(i);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const bool is_return = r < scan.max_range && (o.max_range <= 0.0 || r < o.max_range);
    if (is_return) {
      out.push_back({s.t, s.t + r * dir, true});
    } else if (clear > 0.0) {
      // A no-return beam saw nothing up to its maximum range; trusting that
      // for the first `clear` metres clears glass-free open space (the
      // cartographer "missing data ray length"), off by default because
      // many lasers also report max range for absorbed or specular returns.
      out.push_back({s.t, s.t + clear * dir, false});
    } else {
      ++ignored;
    }
  }
}

void cloudRays(const core::PointCloud& cloud, const core::Pose3& T_world_base,
               const core::Pose3& T_base_sensor, const OccupancyGridOptions& o,
               std::vector<GridRay>& out, std::size_t& ignored) {
  const core::Pose3 T_world_sensor = T_world_base * T_base_sensor;
  const Eigen::Vector2d origin = T_world_sensor.translation().head<2>();
  const Eigen::Matrix3d R_bs = T_base_sensor.rotationMatrix();
  const Eigen::Vector3d t_bs = T_base_sensor.translation();
  const Eigen::Matrix3d R_wb = T_world_base.rotationMatrix();
  const Eigen::Vector3d t_wb = T_world_base.translation();
  const double clear = o.max_range > 0.0 && o.max_free_range > 0.0
                           ? std::min(o.max_free_range, o.max_range)
                           : o.max_free_range;
  for (const Eigen::Vector3f& pf : cloud.points) {
    const Eigen::Vector3d p = pf.cast<double>();
    if (!p.allFinite()) {  // organised clouds mark missing depth with NaN
      ++ignored;
      continue;
    }
    // The z band is in the base frame (height above the robot's base), the
    // usual way to drop floor and ceiling points of a 3D sensor.
    const Eigen::Vector3d p_base = R_bs * p + t_bs;
    if (p_base.z() < o.z_min || p_base.z() > o.z_max) {
      ++ignored;
      continue;
    }
    const Eigen::Vector2d end = (R_wb * p_base + t_wb).head<2>();
    if (o.max_range <= 0.0 || p.norm() < o.max_range) {
      out.push_back({origin, end, true});
    } else if (clear > 0.0 && (end - origin).norm() > 0.0) {
      out.push_back({origin, origin + clear * (end - origin).normalized(), false});
    } else {
      ++ignored;
    }
  }
}

}  // namespace

const core::ParamSchema<OccupancyGridOptions>& OccupancyGridOutput::schema() {
  using O = OccupancyGridOptions;
  using core::ParamRange;
  return detail::schemaOnce<O>("occupancy_grid", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.flagSet("formats", {{"pgm", &O::pgm}, {"png", &O::png}},
              "`pgm` writes `<basename>.pgm`, `png` writes `<basename>.png`; the YAML is always "
              "written");
    s.names("sensors", &O::sensors, "map the data of these sensor ids only (empty: all)");
    s.real("resolution", &O::resolution, ParamRange::openLow(0.0, 100.0), "m per cell",
           "cell size");
    const auto log_odds = [](double OccupancyModel::*member) {
      return [member](O& o) -> double& { return o.model.*member; };
    };
    s.real("log_odds_hit", log_odds(&OccupancyModel::log_odds_hit), ParamRange::openLow(0.0, 1e6),
           "log-odds", "added to the cell of a return (0.85: p = 0.70)");
    s.real("log_odds_miss", log_odds(&OccupancyModel::log_odds_miss),
           ParamRange::openHigh(-1e6, 0.0), "log-odds", "added to a crossed cell (-0.4: p = 0.40)");
    s.real("clamp_min", log_odds(&OccupancyModel::clamp_min), ParamRange::openHigh(-1e6, 0.0),
           "log-odds", "lower clamp (-2: p = 0.12)");
    s.real("clamp_max", log_odds(&OccupancyModel::clamp_max), ParamRange::openLow(0.0, 1e6),
           "log-odds", "upper clamp (3.5: p = 0.97)");
    s.real("occupied_threshold", &O::occupied_threshold, ParamRange::open(0.0, 1.0), "probability",
           "p above: occupied (black), > `free_threshold`; written as `occupied_thresh`");
    s.real("free_threshold", &O::free_threshold, ParamRange::open(0.0, 1.0), "probability",
           "p below: free (white); written as `free_thresh`");
    s.real("max_range", &O::max_range, ParamRange::closed(0.0, 1e9), "m",
           "when > 0, returns at or beyond it are no-return beams (0: the scans' own max_range)");
    s.real("max_free_range", &O::max_free_range, ParamRange::closed(0.0, 1e9), "m",
           "how far a no-return beam clears free space (0: no-return beams change nothing)");
    s.real("margin", &O::margin, ParamRange::closed(0.0, 1e6), "m",
           "unknown border around the data");
    s.integer("max_cells", &O::max_cells, 10000, static_cast<int>(OccupancyGrid::kMaxCells),
              "memory budget: most cells the grid may have (about 10 bytes each); a larger "
              "extent is an error naming it");
    s.real("z_min", &O::z_min, ParamRange::any(), "m, base frame",
           "point clouds: lowest mapped point (drops the floor)");
    s.real("z_max", &O::z_max, ParamRange::any(), "m, base frame",
           "point clouds: highest mapped point, > `z_min` (drops the ceiling)");
  });
}

std::string OccupancyGridOptions::validate(std::string* key) const {
  std::string failed;
  if (core::Status s = OccupancyGridOutput::schema().check(*this, &failed); !s) {
    if (key != nullptr) *key = failed;
    return s.message();
  }
  // The rules that involve two keys.
  auto fail = [&](const char* k, const std::string& why) {
    if (key != nullptr) *key = k;
    return why;
  };
  if (!(occupied_threshold > free_threshold)) {
    return fail("occupied_threshold", "must be a probability in (free_threshold, 1)");
  }
  if (!(z_min < z_max)) return fail("z_max", "must be greater than z_min");
  return {};
}

Result<OccupancyGridOptions> OccupancyGridOutput::optionsFrom(const core::ParameterMap& p) {
  auto o = schema().read(p);
  if (!o.ok()) return o.status();
  std::string key;
  if (const std::string why = o->validate(&key); !why.empty()) {
    return Status::Error(p.describeKey(key) + ": " + why);
  }
  return o;
}

namespace {

// An attached item that can be mapped, with its poses resolved once.
struct MapItem {
  const core::AttachedData* data;
  const core::LaserScan* scan;
  const core::PointCloud* cloud;
  core::Pose3 T_world_base;
  core::Pose3 T_base_sensor;
};

// The attached items of the selected sensors with a supported payload and a
// pose estimate; the others are counted in `stats`.
Result<std::vector<MapItem>> mappableItems(const core::MapSnapshot& snapshot,
                                           const OccupancyGridOptions& options,
                                           OccupancyGridStats& stats) {
  static const std::vector<core::AttachedData> kNone;
  const std::vector<core::AttachedData>& attached = snapshot.attached ? *snapshot.attached : kNone;
  const core::SensorFrames kNoFrames;
  const core::SensorFrames& frames = snapshot.sensor_frames ? *snapshot.sensor_frames : kNoFrames;
  std::vector<MapItem> items;
  items.reserve(attached.size());
  for (const core::AttachedData& a : attached) {
    // Tracks of poses between keyframes (scan_matcher_2d) are no map data.
    if (dynamic_cast<const core::PoseTrack2*>(a.data.get()) != nullptr) continue;
    if (!options.sensors.empty() && std::find(options.sensors.begin(), options.sensors.end(),
                                              a.sensor) == options.sensors.end()) {
      ++stats.skipped_sensor;
      continue;
    }
    MapItem item{&a,
                 dynamic_cast<const core::LaserScan*>(a.data.get()),
                 dynamic_cast<const core::PointCloud*>(a.data.get()),
                 {},
                 {}};
    if (item.scan == nullptr && item.cloud == nullptr) {
      ++stats.skipped_payload;
      continue;
    }
    // The optimised pose: the whole point of rebuilding from the snapshot.
    const std::optional<core::Variable> v = snapshot.estimateOf(a.pose);
    if (!v || !v->type().isPose()) {
      ++stats.skipped_no_pose;  // not committed yet, or marginalised without an estimate
      continue;
    }
    item.T_world_base = core::poseAsPose3(*v);
    if (frames.contains(a.sensor)) {
      auto T_bs = frames.T_base_sensor3(a.sensor, a.stamp);
      if (!T_bs.ok()) return Status::Error("sensor '" + a.sensor + "': " + T_bs.error());
      item.T_base_sensor = *T_bs;
    }
    items.push_back(item);
  }
  return items;
}

// Why no item could be mapped, for the error message.
std::string nothingToMap(std::size_t attached, const OccupancyGridOptions& options,
                         const OccupancyGridStats& stats) {
  if (attached == 0) {
    return "no usable laser returns or point clouds are attached to the poses: either the "
           "data has none (e.g. every reading at or beyond max range, or outside the scan "
           "matcher's [min_range, max_range]), or no plugin keeps its keyframe scans with "
           "Mapper::attachSensorData (scan_matcher_2d does)";
  }
  return std::to_string(attached) +
         " attached item(s), none usable: " + std::to_string(stats.skipped_sensor) +
         " of sensors other than [" +
         (options.sensors.empty() ? std::string("any")
                                  : core::detail::joinNames(options.sensors, ", ")) +
         "], " + std::to_string(stats.skipped_payload) + " neither LaserScan nor PointCloud, " +
         std::to_string(stats.skipped_no_pose) + " without a pose estimate";
}

}  // namespace

Result<OccupancyGrid> OccupancyGridOutput::build(const core::MapSnapshot& snapshot,
                                                 const OccupancyGridOptions& options,
                                                 OccupancyGridStats* stats_out) {
  OccupancyGridStats local;
  OccupancyGridStats& stats = stats_out != nullptr ? *stats_out : local;
  stats = OccupancyGridStats();
  auto found = mappableItems(snapshot, options, stats);
  if (!found.ok()) return found.status();
  const std::vector<MapItem>& items = *found;
  if (items.empty()) {
    const std::size_t attached = snapshot.attached ? snapshot.attached->size() : 0;
    return Status::Error("nothing to map: " + nothingToMap(attached, options, stats));
  }

  std::vector<GridRay> rays;
  std::size_t ignored = 0;
  auto raysOf = [&](const MapItem& item) {
    rays.clear();
    if (item.scan != nullptr) {
      laserRays(*item.scan, item.T_world_base * item.T_base_sensor, options, rays, ignored);
    } else {
      cloudRays(*item.cloud, item.T_world_base, item.T_base_sensor, options, rays, ignored);
    }
  };

  // Pass 1: the extent of every sensor position and beam end.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const MapItem& item : items) {
    const Eigen::Vector2d o = (item.T_world_base * item.T_base_sensor).translation().head<2>();
    lo = lo.cwiseMin(o);
    hi = hi.cwiseMax(o);
    raysOf(item);
    for (const GridRay& r : rays) {
      lo = lo.cwiseMin(r.end);
      hi = hi.cwiseMax(r.end);
    }
  }
  auto grid =
      OccupancyGrid::covering(lo, hi, options.resolution, options.margin, options.max_cells);
  if (!grid.ok()) return grid.status();

  // Pass 2: insert the scans in attach order (the log-odds sum commutes,
  // so the order only matters where clamping saturates).
  ignored = 0;
  for (const MapItem& item : items) {
    raysOf(item);
    grid->insertScan(rays, options.model);
    ++stats.scans;
    stats.rays += rays.size();
  }
  stats.ignored_beams = ignored;
  return grid;
}

std::string OccupancyGridOutput::pgmOf(const OccupancyGrid& grid,
                                       const std::vector<std::uint8_t>& pixels) {
  // Binary PGM (netpbm "P5"), maxval 255, one byte per pixel, as map_saver writes it.
  std::string out = "P5\n# CREATOR: omnimapper occupancy_grid " + exact(grid.resolution()) +
                    " m/pix\n" + std::to_string(grid.width()) + " " +
                    std::to_string(grid.height()) + "\n255\n";
  out.append(reinterpret_cast<const char*>(pixels.data()), pixels.size());
  return out;
}

std::string OccupancyGridOutput::yamlOf(const OccupancyGrid& grid,
                                        const OccupancyGridOptions& options,
                                        const std::string& image_file) {
  return "image: " + image_file + "\nresolution: " + exact(grid.resolution()) + "\norigin: [" +
         exact(grid.origin().x()) + ", " + exact(grid.origin().y()) +
         ", 0.0]\nnegate: 0\noccupied_thresh: " + exact(options.occupied_threshold) +
         "\nfree_thresh: " + exact(options.free_threshold) + "\n";
}

Status OccupancyGridOutput::write(const core::MapSnapshot& snapshot, bool final) const {
  const auto started = std::chrono::steady_clock::now();
  OccupancyGridStats stats;
  auto grid = build(snapshot, options_, &stats);
  if (!grid.ok()) {
    // Early in a run the first keyframes may still wait in the queueing
    // window (no estimate yet): an update writes the first map it can; only
    // the final write insists on having something to map.
    const bool nothing_yet = stats.skipped_sensor + stats.skipped_payload + stats.skipped_no_pose ==
                             (snapshot.attached ? snapshot.attached->size() : 0);
    if (!final && nothing_yet) return Status::Ok();
    return Status::Error("occupancy grid '" + name_ + "': " + grid.error());
  }
  const std::vector<std::uint8_t> pixels =
      grid->toPixels(options_.occupied_threshold, options_.free_threshold);
  const std::filesystem::path base = options_.output_dir / options_.basename;
  if (options_.pgm) {
    if (Status s = io::writeFileAtomic(base.string() + ".pgm", pgmOf(*grid, pixels)); !s) return s;
  }
  if (options_.png) {
    auto png = detail::encodePngGray8(static_cast<std::uint32_t>(grid->width()),
                                      static_cast<std::uint32_t>(grid->height()), pixels);
    if (!png.ok()) return Status::Error("occupancy grid '" + name_ + "': " + png.error());
    if (Status s = io::writeFileAtomic(base.string() + ".png", *png); !s) return s;
  }
  // The YAML last, so whoever sees it also finds the image it names.
  const std::string image = options_.basename + (options_.pgm ? ".pgm" : ".png");
  if (Status s = io::writeFileAtomic(base.string() + ".yaml", yamlOf(*grid, options_, image)); !s)
    return s;
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  auto log = core::namedLogger(kLoggerName);
  log->info(
      "{}: wrote {}.yaml ({} x {} cells at {} m, {} scans, {} beams, {} ignored) in {:.0f} ms",
      name_, base.string(), grid->width(), grid->height(), grid->resolution(), stats.scans,
      stats.rays, stats.ignored_beams, ms);
  if (stats.skipped_no_pose + stats.skipped_payload > 0) {
    log->warn(
        "{}: skipped {} attached item(s) without a pose estimate and {} of other payload types",
        name_, stats.skipped_no_pose, stats.skipped_payload);
  }
  return Status::Ok();
}

Status OccupancyGridOutput::onUpdate(const core::MapSnapshot& snapshot) {
  return options_.write_on_update ? write(snapshot, /*final=*/false) : Status::Ok();
}

Status OccupancyGridOutput::onFinish(const core::MapSnapshot& snapshot) {
  return write(snapshot, /*final=*/true);
}

Status registerOccupancyGridOutput(core::PluginRegistry& registry) {
  return detail::registerOutput<OccupancyGridOutput>(registry, "occupancy_grid");
}

}  // namespace omnimapper::plugins
