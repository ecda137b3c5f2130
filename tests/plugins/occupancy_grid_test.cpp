// OccupancyGridOutput on synthetic rooms: laser scans computed analytically
// in a known rectangular room from known poses (and a sensor extrinsic).
// Checks walls occupied, interior free, outside unknown; that the optimised
// pose estimates are used; the PGM/YAML/PNG files (PNG decoded with zlib and
// compared with the PGM); atomic writes; no data -> a clear error; NaN
// ranges ignored; point clouds; parameter errors; the Mapper hands its
// SensorFrames to the snapshot; and the build time of an Intel-sized map.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "ceres_mapper.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/plugins/occupancy_grid_output.h"
#include "test_data.h"
#include "text_file_util.h"

namespace omnimapper::plugins {
namespace {

using core::Pose2;
using core::Timestamp;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// The room's walls lie on cell centres of the 0.05 m lattice (x.x25 / x.x75),
// so rounding of the analytic endpoints never moves a return across a cell
// boundary. Not symmetric, so a flipped image would be noticed.
struct Room {
  double x0 = -4.975, x1 = 5.975, y0 = -2.975, y1 = 3.975;

  // Distance from s along world angle a to the first wall (s inside).
  double range(const Eigen::Vector2d& s, double a) const {
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = std::numeric_limits<double>::infinity();
    if (d.x() > 1e-12) t = std::min(t, (x1 - s.x()) / d.x());
    if (d.x() < -1e-12) t = std::min(t, (x0 - s.x()) / d.x());
    if (d.y() > 1e-12) t = std::min(t, (y1 - s.y()) / d.y());
    if (d.y() < -1e-12) t = std::min(t, (y0 - s.y()) / d.y());
    return t;
  }
};

// A full-circle scan of `room` by a sensor at world pose T_world_sensor.
std::shared_ptr<core::LaserScan> scanOf(const Room& room, const Pose2& T_world_sensor,
                                        int beams = 1440) {
  auto scan = std::make_shared<core::LaserScan>();
  scan->start_angle = -kPi;
  scan->angle_increment = 2.0 * kPi / beams;
  scan->min_range = 0.1;
  scan->max_range = 30.0;
  for (int i = 0; i < beams; ++i) {
    scan->ranges.push_back(static_cast<float>(
        room.range(T_world_sensor.translation(), T_world_sensor.theta() + scan->angle(i))));
  }
  return scan;
}

const Pose2 kExtrinsic(0.3, -0.1, 0.5);  // T_base_sensor of "laser"

std::vector<Pose2> roomPoses() {
  std::vector<Pose2> poses;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * kPi * k / 8.0;
    poses.emplace_back(0.5 + 2.0 * std::cos(a), 0.5 + 1.2 * std::sin(a), 0.7 * k - 1.0);
  }
  return poses;
}

// A 2D snapshot: pose k = X(k) at t = k s with `poses[k]` as its estimate,
// one scan each, made from the pose composed with kExtrinsic.
core::MapSnapshot roomSnapshot(const std::vector<Pose2>& poses, const Room& room = Room()) {
  core::MapSnapshot s;
  s.dimension = 2;
  s.final = true;
  auto frames = std::make_shared<core::SensorFrames>();
  frames->setStatic("laser", kExtrinsic);
  s.sensor_frames = frames;
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Timestamp t = Timestamp::fromSeconds(static_cast<double>(k));
    s.trajectory[t] = core::X(k);
    s.estimates.insertPose2(core::X(k), poses[k]);
    auto scan = scanOf(room, poses[k] * kExtrinsic);
    scan->laser_pose = Pose2(100, 100, 0);  // must not be used: the estimate is
    attached->push_back({core::X(k), t, "laser", scan});
  }
  s.attached = attached;
  return s;
}

std::uint8_t pixelAt(const OccupancyGrid& g, const std::vector<std::uint8_t>& px,
                     const Eigen::Vector2d& p) {
  auto c = g.cellOf(p);
  EXPECT_TRUE(c) << p.transpose() << " is outside the grid";
  if (!c) return 1;
  const int row = g.height() - 1 - c->y();
  return px[static_cast<std::size_t>(row) * g.width() + c->x()];
}

// Fractions of the cells on the room's walls (corners left out) that are
// occupied, and of the interior cells >= 0.25 m from the walls that are
// free / occupied.
struct RoomCounts {
  double wall_occupied = 0, interior_free = 0;
  int interior_occupied = 0, outside_known = 0;
};
RoomCounts countRoom(const OccupancyGrid& g, const std::vector<std::uint8_t>& px, const Room& room,
                     const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  RoomCounts c;
  const double r = g.resolution();
  int wall = 0, wall_occ = 0;
  for (double x = room.x0 + 0.2; x < room.x1 - 0.2; x += r) {
    for (double y : {room.y0, room.y1}) {
      ++wall;
      wall_occ += pixelAt(g, px, Eigen::Vector2d(x, y) + shift) == 0;
    }
  }
  for (double y = room.y0 + 0.2; y < room.y1 - 0.2; y += r) {
    for (double x : {room.x0, room.x1}) {
      ++wall;
      wall_occ += pixelAt(g, px, Eigen::Vector2d(x, y) + shift) == 0;
    }
  }
  c.wall_occupied = static_cast<double>(wall_occ) / wall;
  int interior = 0, free = 0;
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const Eigen::Vector2d p = g.cellCenter(ix, iy) - shift;
      const std::uint8_t v = px[static_cast<std::size_t>(g.height() - 1 - iy) * g.width() + ix];
      const bool inside = p.x() > room.x0 + 0.25 && p.x() < room.x1 - 0.25 &&
                          p.y() > room.y0 + 0.25 && p.y() < room.y1 - 0.25;
      const bool outside =
          p.x() > room.x1 + r || p.x() < room.x0 - r || p.y() > room.y1 + r || p.y() < room.y0 - r;
      if (inside) {
        ++interior;
        free += v == 254;
        c.interior_occupied += v == 0;
      }
      if (outside) c.outside_known += v != 205;
    }
  }
  c.interior_free = static_cast<double>(free) / interior;
  return c;
}

OccupancyGridOptions defaults() {
  auto o = OccupancyGridOutput::optionsFrom(core::ParameterMap("grid"));
  EXPECT_TRUE(o.ok()) << o.error();
  return *o;
}

using omnimapper::testing::slurp;

TEST(OccupancyGridTest, SyntheticRoomWallsOccupiedInteriorFreeOutsideUnknown) {
  const Room room;
  const auto snapshot = roomSnapshot(roomPoses());
  OccupancyGridStats stats;
  const OccupancyGridOptions o = defaults();
  auto grid = OccupancyGridOutput::build(snapshot, o, &stats);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(stats.scans, 8u);
  EXPECT_EQ(stats.rays, 8u * 1440u);
  EXPECT_EQ(stats.ignored_beams, 0u);
  const auto px = grid->toPixels(o.occupied_threshold, o.free_threshold);
  const RoomCounts c = countRoom(*grid, px, room);
  EXPECT_GT(c.wall_occupied, 0.97);
  EXPECT_GT(c.interior_free, 0.995);
  EXPECT_EQ(c.interior_occupied, 0);
  EXPECT_EQ(c.outside_known, 0);  // no beam passes a wall
  // The extent is the walls plus the 1 m margin, on the 0.05 m lattice.
  EXPECT_NEAR(grid->origin().x(), -6.0, 1e-12);
  EXPECT_NEAR(grid->origin().y(), -4.0, 1e-12);
  EXPECT_EQ(grid->width(), 260);
  EXPECT_EQ(grid->height(), 180);
}

TEST(OccupancyGridTest, UsesTheOptimisedPoseEstimates) {
  const Room room;
  const OccupancyGridOptions o = defaults();
  auto before = OccupancyGridOutput::build(roomSnapshot(roomPoses()), o);
  ASSERT_TRUE(before.ok()) << before.error();
  // Same scans, but the optimiser moved every pose by (1.0, -0.5): the map
  // must move with the estimates (the scans' stored laser_pose is ignored).
  const Eigen::Vector2d shift(1.0, -0.5);
  core::MapSnapshot moved = roomSnapshot(roomPoses());
  for (std::size_t k = 0; k < 8; ++k) {
    const Pose2 p = moved.estimates.pose2(core::X(k));
    moved.estimates.insertPose2(core::X(k), Pose2(p.translation() + shift, p.theta()));
  }
  auto after = OccupancyGridOutput::build(moved, o);
  ASSERT_TRUE(after.ok()) << after.error();
  EXPECT_NEAR((after->origin() - before->origin() - shift).norm(), 0.0, 1e-9);
  const auto px = after->toPixels(o.occupied_threshold, o.free_threshold);
  const RoomCounts c = countRoom(*after, px, room, shift);
  EXPECT_GT(c.wall_occupied, 0.97);
  EXPECT_EQ(c.interior_occupied, 0);
  // The old wall position x = 5.975 is now inside the room: free.
  EXPECT_EQ(pixelAt(*after, px, Eigen::Vector2d(room.x1, 0.0)), 254);
  EXPECT_EQ(pixelAt(*after, px, Eigen::Vector2d(room.x1 + 1.0, 0.0)), 0);

  // One scan alone: its returns lie on the walls at the true pose and off
  // them when the estimate turns by 0.3 rad.
  auto offWall = [&](const core::MapSnapshot& snap) {
    auto g = OccupancyGridOutput::build(snap, o);
    EXPECT_TRUE(g.ok());
    const auto pixels = g->toPixels(o.occupied_threshold, o.free_threshold);
    int n = 0;
    for (int iy = 0; iy < g->height(); ++iy) {
      for (int ix = 0; ix < g->width(); ++ix) {
        const Eigen::Vector2d c = g->cellCenter(ix, iy);
        const double to_wall = std::min({std::abs(c.x() - room.x0), std::abs(c.x() - room.x1),
                                         std::abs(c.y() - room.y0), std::abs(c.y() - room.y1)});
        n += pixels[static_cast<std::size_t>(g->height() - 1 - iy) * g->width() + ix] == 0 &&
             to_wall > 0.06;
      }
    }
    return n;
  };
  const Pose2 p0 = roomPoses()[0];
  EXPECT_EQ(offWall(roomSnapshot({p0})), 0);
  core::MapSnapshot turned = roomSnapshot({p0});
  turned.estimates.insertPose2(core::X(0), Pose2(p0.translation(), p0.theta() + 0.3));
  EXPECT_GT(offWall(turned), 200);
}

TEST(OccupancyGridTest, ExtrinsicComesFromTheSnapshotFrames) {
  const Room room;
  const OccupancyGridOptions o = defaults();
  core::MapSnapshot s = roomSnapshot(roomPoses());
  s.sensor_frames = std::make_shared<core::SensorFrames>();  // forget the extrinsic
  auto wrong = OccupancyGridOutput::build(s, o);
  ASSERT_TRUE(wrong.ok());
  const auto px = wrong->toPixels(o.occupied_threshold, o.free_threshold);
  EXPECT_LT(countRoom(*wrong, px, room).wall_occupied, 0.5);
}

TEST(OccupancyGridTest, NanAndNoReturnBeamsAreIgnoredByDefault) {
  const Room room;
  const OccupancyGridOptions o = defaults();
  auto clean = OccupancyGridOutput::build(roomSnapshot(roomPoses()), o);
  ASSERT_TRUE(clean.ok());

  core::MapSnapshot s = roomSnapshot(roomPoses());
  // An extra scan at pose 0 of nothing but NaN, +inf and max-range beams.
  auto junk = std::make_shared<core::LaserScan>(*scanOf(room, roomPoses()[0] * kExtrinsic, 360));
  for (std::size_t i = 0; i < junk->ranges.size(); ++i) {
    junk->ranges[i] = i % 3 == 0   ? std::numeric_limits<float>::quiet_NaN()
                      : i % 3 == 1 ? std::numeric_limits<float>::infinity()
                                   : 30.0f;  // == max_range: no return
  }
  auto attached = std::make_shared<std::vector<core::AttachedData>>(*s.attached);
  attached->push_back({core::X(0), Timestamp::fromSeconds(0.0), "laser", junk});
  s.attached = attached;
  OccupancyGridStats stats;
  auto grid = OccupancyGridOutput::build(s, o, &stats);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(stats.scans, 9u);
  EXPECT_EQ(stats.ignored_beams, 360u);
  ASSERT_EQ(grid->width(), clean->width());
  ASSERT_EQ(grid->height(), clean->height());
  EXPECT_EQ(grid->toPixels(0.65, 0.196), clean->toPixels(0.65, 0.196));
  for (int iy = 0; iy < grid->height(); ++iy) {
    for (int ix = 0; ix < grid->width(); ++ix) {
      ASSERT_EQ(grid->logOdds(ix, iy), clean->logOdds(ix, iy));
    }
  }

  // With max_free_range the max-range beams (not NaN, not inf) clear space
  // up to that distance, and only them.
  core::MapSnapshot only_junk = s;
  only_junk.attached = std::make_shared<std::vector<core::AttachedData>>(
      std::vector<core::AttachedData>{attached->back()});
  OccupancyGridOptions clearing = o;
  clearing.max_free_range = 2.0;
  auto cleared = OccupancyGridOutput::build(only_junk, clearing, &stats);
  ASSERT_TRUE(cleared.ok()) << cleared.error();
  EXPECT_EQ(stats.ignored_beams, 240u);
  EXPECT_EQ(stats.rays, 120u);
  const Pose2 sensor = roomPoses()[0] * kExtrinsic;
  int cleared_cells = 0, beyond = 0;
  for (int iy = 0; iy < cleared->height(); ++iy) {
    for (int ix = 0; ix < cleared->width(); ++ix) {
      const double d = (cleared->cellCenter(ix, iy) - sensor.translation()).norm();
      const float l = cleared->logOdds(ix, iy);
      EXPECT_TRUE(l == 0.0f || l == -0.4f) << l;
      if (l != 0.0f) ++cleared_cells;
      if (l != 0.0f && d > 2.0 + 0.05) ++beyond;
    }
  }
  EXPECT_GT(cleared_cells, 500);
  EXPECT_EQ(beyond, 0);
}

TEST(OccupancyGridTest, OneScanIsOneUpdatePerCell) {
  // Two beams of one scan crossing the same cells count once there, and a
  // return's cell is not cleared by a neighbour beam of the same scan.
  OccupancyGrid g(Eigen::Vector2d(0, 0), 1.0, 10, 3);
  OccupancyModel m;
  std::vector<GridRay> rays = {{{0.5, 1.5}, {5.5, 1.5}, true},
                               {{0.5, 1.5}, {8.5, 1.5}, true},
                               {{0.5, 1.5}, {8.7, 1.6}, true}};
  g.insertScan(rays, m);
  EXPECT_FLOAT_EQ(g.logOdds(0, 1), -0.4f);
  EXPECT_FLOAT_EQ(g.logOdds(3, 1), -0.4f);
  EXPECT_FLOAT_EQ(g.logOdds(5, 1), 0.85f);  // a return, crossed by the longer beam
  EXPECT_FLOAT_EQ(g.logOdds(8, 1), 0.85f);  // two returns, one update
  EXPECT_FLOAT_EQ(g.logOdds(9, 1), 0.0f);
  EXPECT_FLOAT_EQ(g.logOdds(3, 0), 0.0f);
  for (int k = 0; k < 20; ++k) g.insertScan(rays, m);
  EXPECT_FLOAT_EQ(g.logOdds(3, 1), -2.0f);  // clamped
  EXPECT_FLOAT_EQ(g.logOdds(8, 1), 3.5f);
  EXPECT_EQ(g.cellUpdates(), 21u * 9u);  // cells 0..8 of row 1 per scan

  // A diagonal crosses every cell on its way (Amanatides-Woo), none twice.
  OccupancyGrid d(Eigen::Vector2d(0, 0), 1.0, 10, 10);
  d.insertScan({{{0.2, 0.5}, {7.7, 4.1}, true}}, m);
  EXPECT_EQ(d.cellUpdates(), 1u + 7u + 4u);
  // A beam leaving the grid is clipped, not traced to its far end.
  OccupancyGrid c(Eigen::Vector2d(0, 0), 1.0, 4, 4);
  c.insertScan({{{0.5, 0.5}, {1e9, 0.5}, true}}, m);
  EXPECT_EQ(c.cellUpdates(), 4u);
}

// ---- files ----------------------------------------------------------------

struct Pgm {
  int width = 0, height = 0, maxval = 0;
  std::string comment;
  std::string pixels;
};
Pgm parsePgm(const std::string& bytes) {
  Pgm p;
  std::istringstream in(bytes);
  std::string magic;
  std::getline(in, magic);
  EXPECT_EQ(magic, "P5");
  std::getline(in, p.comment);
  in >> p.width >> p.height >> p.maxval;
  in.get();  // the single whitespace before the raster
  p.pixels = bytes.substr(static_cast<std::size_t>(in.tellg()));
  return p;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  auto b = [&](std::size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(s[i]));
  };
  return b(at) << 24 | b(at + 1) << 16 | b(at + 2) << 8 | b(at + 3);
}

struct Png {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  std::string pixels;  // filter bytes removed
};
Png decodePng(const std::string& file) {
  Png png;
  EXPECT_EQ(file.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t at = 8;
  std::string idat;
  std::vector<std::string> types;
  while (at + 12 <= file.size()) {
    const std::uint32_t len = be32(file, at);
    const std::string type = file.substr(at + 4, 4);
    const std::string data = file.substr(at + 8, len);
    const uLong crc =
        crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(file.data() + at + 4), len + 4);
    EXPECT_EQ(be32(file, at + 8 + len), static_cast<std::uint32_t>(crc)) << type;
    types.push_back(type);
    if (type == "IHDR") {
      EXPECT_EQ(len, 13u);
      png.width = be32(data, 0);
      png.height = be32(data, 4);
      png.bit_depth = data[8];
      png.color_type = data[9];
      EXPECT_EQ(data.substr(10, 3), std::string(3, '\0'));
    } else if (type == "IDAT") {
      idat += data;
    }
    at += 12 + len;
  }
  EXPECT_EQ(at, file.size());
  EXPECT_EQ(types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  std::string raw(static_cast<std::size_t>(png.height) * (png.width + 1), '\0');
  uLongf raw_len = raw.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_len,
                       reinterpret_cast<const Bytef*>(idat.data()), idat.size()),
            Z_OK);
  EXPECT_EQ(raw_len, raw.size());
  for (std::uint32_t row = 0; row < png.height; ++row) {
    const std::size_t start = static_cast<std::size_t>(row) * (png.width + 1);
    EXPECT_EQ(raw[start], '\0') << "filter type of row " << row;
    png.pixels += raw.substr(start + 1, png.width);
  }
  return png;
}

std::map<std::string, std::string> parseYaml(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(": ");
    if (colon != std::string::npos) out[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return out;
}

TEST(OccupancyGridTest, WritesPgmYamlAndPngThatAgree) {
  const auto dir = testing::scratchDir("occupancy_grid");
  core::ParameterMap p("output.plugins.grid.params");
  p.set("output_dir", dir.string());
  p.set("basename", "room");
  auto options = OccupancyGridOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  OccupancyGridOutput out("grid", *options);
  const auto snapshot = roomSnapshot(roomPoses());
  ASSERT_TRUE(out.onUpdate(snapshot).ok());  // write_on_update is off: nothing yet
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  ASSERT_TRUE(out.onFinish(snapshot).ok());

  // Exactly the three files: no temporary left behind.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"room.pgm", "room.png", "room.yaml"}));

  auto grid = OccupancyGridOutput::build(snapshot, *options);
  ASSERT_TRUE(grid.ok());
  const auto expected = grid->toPixels(options->occupied_threshold, options->free_threshold);

  const std::string pgm_bytes = slurp(dir / "room.pgm");
  EXPECT_EQ(
      pgm_bytes.rfind("P5\n# CREATOR: omnimapper occupancy_grid 0.05 m/pix\n260 180\n255\n", 0),
      0u);
  const Pgm pgm = parsePgm(pgm_bytes);
  EXPECT_EQ(pgm.width, 260);
  EXPECT_EQ(pgm.height, 180);
  EXPECT_EQ(pgm.maxval, 255);
  ASSERT_EQ(pgm.pixels.size(), 260u * 180u);
  EXPECT_EQ(pgm.pixels, std::string(expected.begin(), expected.end()));
  for (unsigned char v : pgm.pixels) ASSERT_TRUE(v == 0 || v == 205 || v == 254) << int(v);

  // Row 0 is the top edge y = 5.0 (the top wall 3.975 plus the 1 m margin,
  // rounded up to the lattice); rows count down from there.
  const Room room;
  const int top_row = static_cast<int>(std::floor((5.0 - room.y1) / 0.05));
  const int bottom_row = static_cast<int>(std::floor((5.0 - room.y0) / 0.05));
  const int mid_col = static_cast<int>(std::floor((0.5 - -6.0) / 0.05));
  EXPECT_EQ(static_cast<unsigned char>(pgm.pixels[top_row * 260 + mid_col]), 0);
  EXPECT_EQ(static_cast<unsigned char>(pgm.pixels[bottom_row * 260 + mid_col]), 0);
  EXPECT_EQ(static_cast<unsigned char>(pgm.pixels[(top_row + 10) * 260 + mid_col]), 254);
  EXPECT_EQ(static_cast<unsigned char>(pgm.pixels[(top_row - 10) * 260 + mid_col]), 205);

  const auto yaml = parseYaml(slurp(dir / "room.yaml"));
  EXPECT_EQ(yaml.at("image"), "room.pgm");
  EXPECT_EQ(yaml.at("resolution"), "0.05");
  EXPECT_EQ(yaml.at("origin"), "[-6.0, -4.0, 0.0]");
  EXPECT_EQ(yaml.at("negate"), "0");
  EXPECT_EQ(yaml.at("occupied_thresh"), "0.65");
  EXPECT_EQ(yaml.at("free_thresh"), "0.196");
  // The printed numbers read back to the grid's own doubles.
  EXPECT_EQ(std::strtod(yaml.at("resolution").c_str(), nullptr), grid->resolution());
  EXPECT_EQ(std::strtod(yaml.at("origin").c_str() + 1, nullptr), grid->origin().x());

  const Png png = decodePng(slurp(dir / "room.png"));
  EXPECT_EQ(png.width, 260u);
  EXPECT_EQ(png.height, 180u);
  EXPECT_EQ(png.bit_depth, 8);
  EXPECT_EQ(png.color_type, 0);
  EXPECT_EQ(png.pixels, pgm.pixels);

  // A second write replaces the files in place, again without temporaries.
  ASSERT_TRUE(out.onFinish(snapshot).ok());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            3);
}

TEST(OccupancyGridTest, PngOnlyYamlNamesThePng) {
  const auto dir = testing::scratchDir("occupancy_grid_png");
  core::ParameterMap p("grid");
  p.set("output_dir", dir.string());
  p.set("formats", "png");
  p.set("write_on_update", true);
  auto options = OccupancyGridOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  OccupancyGridOutput out("grid", *options);
  ASSERT_TRUE(out.onUpdate(roomSnapshot(roomPoses())).ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "map.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "map.pgm"));
  EXPECT_EQ(parseYaml(slurp(dir / "map.yaml")).at("image"), "map.png");
}

TEST(OccupancyGridTest, NoAttachedScansIsAClearErrorNotACrash) {
  const auto dir = testing::scratchDir("occupancy_grid_empty");
  core::ParameterMap p("grid");
  p.set("output_dir", dir.string());
  p.set("write_on_update", true);
  auto options = OccupancyGridOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok());
  OccupancyGridOutput out("grid", *options);
  core::MapSnapshot empty;
  empty.estimates.insertPose2(core::X(0), Pose2());
  empty.trajectory[Timestamp()] = core::X(0);
  EXPECT_TRUE(out.onUpdate(empty).ok());  // early in a run: nothing yet, no file
  const core::Status s = out.onFinish(empty);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("occupancy grid 'grid': nothing to map"));
  EXPECT_THAT(s.message(), HasSubstr("attachSensorData"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));

  // Data of another sensor, or of poses without an estimate: said so.
  core::MapSnapshot other = roomSnapshot(roomPoses());
  OccupancyGridOptions only_lidar = *options;
  only_lidar.sensors = {"lidar"};
  auto g = OccupancyGridOutput::build(other, only_lidar);
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("8 of sensors other than [lidar]"));
  core::MapSnapshot no_poses = roomSnapshot(roomPoses());
  no_poses.estimates = core::Values();
  g = OccupancyGridOutput::build(no_poses, *options);
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("8 without a pose estimate"));
}

TEST(OccupancyGridTest, PointCloudsInTheZBandAreProjected) {
  const Room room;
  core::MapSnapshot s = roomSnapshot(roomPoses());
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  for (const core::AttachedData& a : *s.attached) {
    // The same beams as 3D points: walls at z = +0.5, floor points at -0.4
    // (base frame; the extrinsic is planar, so sensor z = base z).
    const auto& scan = static_cast<const core::LaserScan&>(*a.data);
    auto cloud = std::make_shared<core::PointCloud>();
    for (const Eigen::Vector2d& q : scan.points()) {
      cloud->points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.5f);
      cloud->points.emplace_back(static_cast<float>(0.5 * q.x()), static_cast<float>(0.5 * q.y()),
                                 -0.4f);
    }
    cloud->points.emplace_back(std::nanf(""), 0.f, 0.f);
    cloud->width = static_cast<std::uint32_t>(cloud->points.size());
    attached->push_back({a.pose, a.stamp, "depth", cloud});
  }
  s.sensor_frames = [] {
    auto f = std::make_shared<core::SensorFrames>();
    f->setStatic("depth", kExtrinsic);
    return f;
  }();
  s.attached = attached;
  OccupancyGridOptions o = defaults();
  o.z_min = 0.0;
  o.z_max = 2.0;
  OccupancyGridStats stats;
  auto grid = OccupancyGridOutput::build(s, o, &stats);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(stats.ignored_beams, 8u * 1441u);  // the floor points and the NaN
  const RoomCounts c = countRoom(*grid, grid->toPixels(0.65, 0.196), room);
  EXPECT_GT(c.wall_occupied, 0.97);
  EXPECT_EQ(c.interior_occupied, 0);
}

TEST(OccupancyGridTest, ParameterErrorsNameTheKey) {
  auto bad = [](const char* key, auto value) {
    core::ParameterMap p("output.plugins.grid.params");
    p.set(key, value, 7);
    auto o = OccupancyGridOutput::optionsFrom(p);
    EXPECT_FALSE(o.ok()) << key;
    return o.ok() ? std::string() : o.error();
  };
  EXPECT_THAT(bad("resolution", 0.0), HasSubstr("output.plugins.grid.params.resolution (line 7)"));
  EXPECT_THAT(bad("log_odds_miss", 0.3), HasSubstr("log_odds_miss (line 7): 0.3 is out of range [-1e+06, 0)"));
  EXPECT_THAT(bad("free_threshold", 0.7), HasSubstr("occupied_threshold"));
  EXPECT_THAT(bad("formats", "pgm,jpeg"), HasSubstr("unknown format 'jpeg'"));
  EXPECT_THAT(bad("resoluton", 0.1), HasSubstr("resoluton"));
  EXPECT_THAT(bad("basename", "a/b"), HasSubstr("plain file name"));
  EXPECT_THAT(bad("margin", -1.0), HasSubstr("margin"));

  core::ParameterMap ok("grid");
  ok.set("sensors", "laser, lidar");
  ok.set("resolution", 0.1);
  ok.set("max_range", 20);  // an integer is fine for a double
  auto o = OccupancyGridOutput::optionsFrom(ok);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_EQ(o->sensors, (std::vector<std::string>{"laser", "lidar"}));
  EXPECT_EQ(o->resolution, 0.1);
  EXPECT_EQ(o->max_range, 20.0);
  EXPECT_EQ(o->basename, "map");
  EXPECT_TRUE(o->pgm && o->png && !o->write_on_update);
}

TEST(OccupancyGridTest, TooLargeAnExtentIsAnError) {
  OccupancyGridOptions o = defaults();
  o.resolution = 0.001;  // 13 x 9 m at 1 mm: 117 M cells
  auto g = OccupancyGridOutput::build(roomSnapshot(roomPoses()), o);
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("coarser resolution"));
}

// ---- with the Mapper --------------------------------------------------------

class Forward : public core::PosePlugin {
 public:
  std::string name() const override { return "odom"; }
  core::RelativeMotion relativePose(Timestamp t0, Timestamp t1) const override {
    const double dt = core::secondsBetween(t0, t1);
    return core::RelativeMotion::available(Pose2(dt, 0, 0.2 * dt),
                                           Eigen::Matrix3d::Identity() * 0.01);
  }
};

TEST(OccupancyGridTest, MapperSnapshotsCarryTheSensorFrames) {
  const Room room;
  core::MapperOptions mo;
  mo.dimension = 2;
  mo.anchor = core::AnchorMode::kConstant;
  auto mapper = testing::makeCeresMapper(mo);
  ASSERT_TRUE(mapper);
  mapper->addPoseSource(std::make_shared<Forward>());
  mapper->sensorFrames().setStatic("laser", kExtrinsic);
  for (int k = 0; k < 6; ++k) {
    const core::Key key = mapper->getSymbolAtTime(Timestamp::fromSeconds(0.5 * k));
    const Pose2 T_world_base = mapper->estimate(key)->pose2();  // consistent odometry
    ASSERT_TRUE(
        mapper->attachSensorData(key, "laser", scanOf(room, T_world_base * kExtrinsic)).ok());
  }
  const auto dir = testing::scratchDir("occupancy_grid_mapper");
  OccupancyGridOptions o = defaults();
  o.output_dir = dir;
  auto out = std::make_shared<OccupancyGridOutput>("grid", o);
  mapper->addOutput(out);
  ASSERT_TRUE(mapper->finish().ok());
  EXPECT_EQ(mapper->statistics().output_errors, 0u);
  const auto snapshot = mapper->latestSnapshot();
  ASSERT_TRUE(snapshot && snapshot->sensor_frames);
  auto T_bs = snapshot->sensor_frames->T_base_sensor2("laser", Timestamp());
  ASSERT_TRUE(T_bs.ok());
  EXPECT_TRUE(T_bs->isApprox(kExtrinsic));
  auto grid = OccupancyGridOutput::build(*snapshot, o);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_GT(countRoom(*grid, grid->toPixels(0.65, 0.196), room).wall_occupied, 0.9);
  EXPECT_TRUE(std::filesystem::exists(dir / "map.yaml"));
}

// ---- cost ---------------------------------------------------------------------

// Speed is a benchmark figure, not a test bar (docs/benchmarks.md): this
// checks the work done; the time is printed for information only.
TEST(OccupancyGridTest, LongBeamStressTracesEveryBeam) {
  // 910 scans of 180 beams (1 deg) in a 40 x 40 m room at 5 cm, as the
  // Intel lab log has, but with beams of 24 m on average (Intel's: 4.8 m),
  // so about five times Intel's cell updates.
  Room big;
  big.x0 = -19.975;
  big.x1 = 19.975;
  big.y0 = -19.975;
  big.y1 = 19.975;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(-15.0, 15.0), yaw(-kPi, kPi);
  core::MapSnapshot s;
  s.dimension = 2;
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  for (int k = 0; k < 910; ++k) {
    const Pose2 pose(pos(rng), pos(rng), yaw(rng));
    s.estimates.insertPose2(core::X(k), pose);
    auto scan = scanOf(big, pose, 180);
    scan->start_angle = -kPi / 2;  // a 180 deg field of view
    scan->angle_increment = kPi / 180;
    scan->max_range = 80.0;
    for (int i = 0; i < 180; ++i) {
      scan->ranges[i] =
          static_cast<float>(big.range(pose.translation(), pose.theta() + scan->angle(i)));
    }
    attached->push_back({core::X(k), Timestamp::fromSeconds(k), "laser", scan});
  }
  s.attached = attached;
  const auto start = std::chrono::steady_clock::now();
  OccupancyGridStats stats;
  auto grid = OccupancyGridOutput::build(s, defaults(), &stats);
  const auto pixels = grid.ok() ? grid->toPixels(0.65, 0.196) : std::vector<std::uint8_t>();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(stats.rays, 910u * 180u);
  std::cout << "long-beam grid: " << grid->width() << " x " << grid->height() << " cells, "
            << stats.rays << " beams, " << grid->cellUpdates() << " cell updates in " << seconds
            << " s\n";
  EXPECT_GT(grid->cellUpdates(), 910u * 180u * 100u);  // beams of ~24 m at 5 cm cells
}

TEST(OccupancyGridTest, IntelLabBuildsTheLabMap) {
  // The Intel Research Lab log with corrected laser poses (Radish, via the
  // CARMEN "corrected" logs): FLASER n r_1..r_n x y theta odom_x odom_y
  // odom_theta t host t_logger. The laser poses become the estimates.
  const auto path = testing::dataPath("laser2d/radish_corrected/intel-corrected.log.gz");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  gzFile in = gzopen(path.c_str(), "rb");
  ASSERT_NE(in, nullptr);
  core::MapSnapshot s;
  s.dimension = 2;
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  std::vector<char> line(1 << 16);
  while (gzgets(in, line.data(), static_cast<int>(line.size())) != nullptr) {
    std::istringstream fields(line.data());
    std::string tag;
    int n = 0;
    if (!(fields >> tag >> n) || tag != "FLASER") continue;
    auto scan = std::make_shared<core::LaserScan>();
    scan->ranges.resize(static_cast<std::size_t>(n));
    for (float& r : scan->ranges) fields >> r;
    double x = 0, y = 0, theta = 0, t = 0;
    fields >> x >> y >> theta >> t >> t >> t >> t;  // odometry skipped, then the stamp
    scan->start_angle = -kPi / 2;
    scan->angle_increment = kPi / n;  // 180 beams over 180 deg
    scan->min_range = 0.01;
    scan->max_range = 50.0;  // the SICK's 81.9 m "no return" readings are beyond
    const core::Key key = core::X(attached->size());
    s.estimates.insertPose2(key, Pose2(x, y, theta));
    attached->push_back({key, Timestamp::fromSeconds(t), "laser", scan});
  }
  gzclose(in);
  ASSERT_EQ(attached->size(), 910u);
  s.attached = attached;
  const auto start = std::chrono::steady_clock::now();
  OccupancyGridStats stats;
  auto grid = OccupancyGridOutput::build(s, defaults(), &stats);
  ASSERT_TRUE(grid.ok()) << grid.error();
  const auto pixels = grid->toPixels(0.65, 0.196);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "Intel: " << grid->width() << " x " << grid->height() << " cells, " << stats.rays
            << " beams, " << grid->cellUpdates() << " cell updates in " << seconds << " s\n";
  EXPECT_EQ(stats.scans, 910u);
  // About 40 x 40 m (the lab is ~30 m across; returns reach out of windows).
  EXPECT_GT(grid->width() * grid->resolution(), 25.0);
  EXPECT_LT(grid->width() * grid->resolution(), 80.0);
  EXPECT_LT(grid->height() * grid->resolution(), 80.0);
  const auto occupied = std::count(pixels.begin(), pixels.end(), 0);
  const auto free = std::count(pixels.begin(), pixels.end(), 254);
  EXPECT_GT(free, 5 * occupied);  // corridors and rooms, thin walls
  EXPECT_GT(occupied, 5000);
  // The files too, for a look (compare with intel-corrected.png beside the log).
  OccupancyGridOptions o = defaults();
  o.output_dir = testing::scratchDir("occupancy_grid_intel");
  o.basename = "intel";
  EXPECT_TRUE(OccupancyGridOutput("grid", o).onFinish(s).ok());
}

}  // namespace
}  // namespace omnimapper::plugins
