// OccupancyGrid: a 2D log-odds occupancy grid (Thrun, Burgard, Fox,
// "Probabilistic Robotics", ch. 9) that the "occupancy_grid" output plugin
// fills from beams in the world plane. Usable on its own.
//
// Geometry. Cell (ix, iy) covers [origin.x + ix * r, origin.x + (ix + 1) * r)
// x [origin.y + iy * r, origin.y + (iy + 1) * r), r = resolution (m/cell);
// ix grows with world x, iy with world y. `origin` is the world position of
// the lower-left corner of cell (0, 0), i.e. the map_server "origin".
//
// Values. Each cell holds the log-odds l = log(p / (1 - p)) of being
// occupied; 0 (p = 0.5) is the prior of a cell never observed. insertScan()
// applies the update of table 9.1 with a constant inverse sensor model:
// log_odds_hit to the cell of each return, log_odds_miss to the cells a beam
// crosses before it, each clamped to [clamp_min, clamp_max].
//
// Thread-safety: a plain value type; concurrent const reads are safe, writes
// need external synchronisation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::plugins {

/// The constant inverse sensor model and its clamping, all in log-odds.
struct OccupancyModel {
  double log_odds_hit = 0.85;   ///< added to a return's cell (> 0; p = 0.70)
  double log_odds_miss = -0.4;  ///< added to a crossed cell (< 0; p = 0.40)
  double clamp_min = -2.0;      ///< lower bound (< 0; p = 0.12)
  double clamp_max = 3.5;       ///< upper bound (> 0; p = 0.97)
};

/// One beam in the world plane (m): from the sensor at `origin` to `end`.
/// `hit`: `end` is a return (its cell is occupied); otherwise the beam only
/// clears the cells it crosses (a no-return beam cut at max_free_range).
struct GridRay {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  bool hit = true;
};

class OccupancyGrid {
 public:
  /// Largest number of cells a grid may have (8 bytes each while building).
  static constexpr std::int64_t kMaxCells = 100'000'000;

  /// A grid covering the box [lo, hi] grown by `margin` (m) on every side,
  /// with its origin on the lattice of integer multiples of `resolution`, so
  /// that grids of the same resolution share cell boundaries. Error for a
  /// non-positive resolution, a negative margin, a non-finite or empty box,
  /// or more than `max_cells` cells (at most kMaxCells).
  static core::Result<OccupancyGrid> covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                              double resolution, double margin,
                                              std::int64_t max_cells = kMaxCells);

  /// An unknown grid of width x height cells (both >= 1).
  OccupancyGrid(const Eigen::Vector2d& origin, double resolution, int width, int height);

  const Eigen::Vector2d& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  int width() const { return width_; }
  int height() const { return height_; }

  /// The cell holding world point p (m); nullopt outside the grid.
  std::optional<Eigen::Vector2i> cellOf(const Eigen::Vector2d& p) const;
  /// World position (m) of the centre of cell (ix, iy).
  Eigen::Vector2d cellCenter(int ix, int iy) const;
  /// Log-odds of cell (ix, iy); the cell must be inside the grid.
  float logOdds(int ix, int iy) const { return cells_[index(ix, iy)].log_odds; }
  /// p(occupied) = 1 - 1 / (1 + exp(l)) of cell (ix, iy).
  double probability(int ix, int iy) const;

  /// Inserts the beams of one scan (one sensor reading): every cell the
  /// scan touches is updated once, returns first (a cell holding a return
  /// is not also cleared by a neighbouring beam of the same scan), then the
  /// cells crossed by the beams. Beam parts outside the grid are ignored.
  void insertScan(const std::vector<GridRay>& rays, const OccupancyModel& model);

  /// Cells updated by insertScan so far (each scan counts a cell once).
  std::uint64_t cellUpdates() const { return cell_updates_; }

  /// map_server pixels, row-major, row 0 = the top of the map (largest y):
  /// 0 (black) when p > occupied_threshold, 254 (white) when
  /// p < free_threshold, 205 (grey, unknown) otherwise.
  std::vector<std::uint8_t> toPixels(double occupied_threshold, double free_threshold) const;

 private:
  std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(ix);
  }
  // Adds `delta` to the cell unless this scan already updated it.
  void update(std::size_t i, float delta, const OccupancyModel& model);
  // Calls update() with `miss` for each cell the segment crosses, the cell
  // of `b` excluded (Amanatides-Woo traversal).
  void traceFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b, float miss,
                 const OccupancyModel& model);

  Eigen::Vector2d origin_;
  double resolution_;
  int width_;
  int height_;
  // Value and update mark side by side: the traversal touches both, and one
  // cache line per cell instead of two is most of its cost on large maps.
  struct Cell {
    float log_odds = 0.0f;
    std::uint32_t last_scan = 0;  ///< number of the scan that last updated it
  };
  std::vector<Cell> cells_;
  std::uint32_t scan_ = 0;
  std::uint64_t cell_updates_ = 0;
};

}  // namespace omnimapper::plugins
