#include "omnimapper/plugins/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace omnimapper::plugins {

core::Result<OccupancyGrid> OccupancyGrid::covering(const Eigen::Vector2d& lo,
                                                    const Eigen::Vector2d& hi, double resolution,
                                                    double margin, std::int64_t max_cells) {
  max_cells = std::clamp<std::int64_t>(max_cells, 1, kMaxCells);
  if (!std::isfinite(resolution) || !(resolution > 0.0)) {
    return core::Status::Error("occupancy grid: resolution must be > 0, got " +
                               std::to_string(resolution));
  }
  if (!std::isfinite(margin) || margin < 0.0) {
    return core::Status::Error("occupancy grid: margin must be >= 0, got " +
                               std::to_string(margin));
  }
  if (!lo.allFinite() || !hi.allFinite() || lo.x() > hi.x() || lo.y() > hi.y()) {
    return core::Status::Error("occupancy grid: the data has no finite extent");
  }
  // Lattice-aligned bounds: cell k covers [k r, (k + 1) r), so the same
  // world point falls on the same cell boundary in every map of resolution r.
  const double kx0 = std::floor((lo.x() - margin) / resolution);
  const double ky0 = std::floor((lo.y() - margin) / resolution);
  const double kx1 = std::floor((hi.x() + margin) / resolution);
  const double ky1 = std::floor((hi.y() + margin) / resolution);
  const double w = kx1 - kx0 + 1.0;
  const double h = ky1 - ky0 + 1.0;
  if (!(w * h <= static_cast<double>(max_cells))) {
    // %g: an outlier pose can make these 300-digit numbers under std::to_string.
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "occupancy grid: the data spans %g x %g m (x %g .. %g, y %g .. %g), %g x %g "
                  "cells at %g m/cell, more than max_cells (%lld); use a coarser resolution, a "
                  "smaller max_range, or raise max_cells (an outlier pose can cause this)",
                  w * resolution, h * resolution, lo.x(), hi.x(), lo.y(), hi.y(), w, h, resolution,
                  static_cast<long long>(max_cells));
    return core::Status::Error(buf);
  }
  return OccupancyGrid(Eigen::Vector2d(kx0 * resolution, ky0 * resolution), resolution,
                       static_cast<int>(w), static_cast<int>(h));
}

OccupancyGrid::OccupancyGrid(const Eigen::Vector2d& origin, double resolution, int width,
                             int height)
    : origin_(origin),
      resolution_(resolution),
      width_(std::max(width, 1)),
      height_(std::max(height, 1)),
      cells_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_)) {}

std::optional<Eigen::Vector2i> OccupancyGrid::cellOf(const Eigen::Vector2d& p) const {
  const double u = (p.x() - origin_.x()) / resolution_;
  const double v = (p.y() - origin_.y()) / resolution_;
  if (!(u >= 0.0 && v >= 0.0 && u < width_ && v < height_)) return std::nullopt;  // NaN too
  return Eigen::Vector2i(static_cast<int>(u), static_cast<int>(v));
}

Eigen::Vector2d OccupancyGrid::cellCenter(int ix, int iy) const {
  return origin_ + resolution_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

double OccupancyGrid::probability(int ix, int iy) const {
  return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(logOdds(ix, iy))));
}

void OccupancyGrid::update(std::size_t i, float delta, const OccupancyModel& model) {
  // Table 9.1: l_t = l_{t-1} + inverse_sensor_model - l_0, with l_0 = 0 (the
  // prior p = 0.5). Once per cell and scan, as the table iterates over the
  // cells of the perceptual field rather than over beams: near the sensor
  // many beams of one scan cross the same cell, and counting each would make
  // one scan as strong as dozens. Clamping (OctoMap's policy, Hornung et al.
  // 2013, sec. III-C) keeps a cell able to change when the world does.
  Cell& c = cells_[i];
  if (c.last_scan == scan_) return;
  c.last_scan = scan_;
  c.log_odds = std::clamp(c.log_odds + delta, static_cast<float>(model.clamp_min),
                          static_cast<float>(model.clamp_max));
  ++cell_updates_;
}

void OccupancyGrid::traceFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b, float miss,
                              const OccupancyModel& model) {
  // Grid coordinates: cell (i, j) is [i, i + 1) x [j, j + 1).
  Eigen::Vector2d u0 = (a - origin_) / resolution_;
  Eigen::Vector2d u1 = (b - origin_) / resolution_;
  if (!u0.allFinite() || !u1.allFinite()) return;

  // Clip the segment to the grid box [0, w] x [0, h] (Liang-Barsky), so that
  // a beam reaching far outside costs only the cells inside.
  const Eigen::Vector2d d = u1 - u0;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {u0.x(), width_ - u0.x(), u0.y(), height_ - u0.y()};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return;  // parallel to this edge and outside
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return;
  }
  const bool end_clipped = t1 < 1.0;
  u1 = u0 + t1 * d;
  u0 = u0 + t0 * d;

  // Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing"
  // (Eurographics 1987), in 2D: from the start cell, step into the x or y
  // neighbour whose boundary the segment crosses first (smaller tMax).
  // Unlike Bresenham it visits every cell the segment passes through, so no
  // cell between the sensor and a wall is skipped. The number of steps per
  // axis is fixed up front, so rounding in tMax can change the order of
  // steps near a corner but never where the walk ends.
  int ix = static_cast<int>(std::floor(u0.x()));
  int iy = static_cast<int>(std::floor(u0.y()));
  const int ex = static_cast<int>(std::floor(u1.x()));
  const int ey = static_cast<int>(std::floor(u1.y()));
  const int step_x = ex >= ix ? 1 : -1;
  const int step_y = ey >= iy ? 1 : -1;
  int nx = std::abs(ex - ix);
  int ny = std::abs(ey - iy);
  const double inf = std::numeric_limits<double>::infinity();
  const double dx = u1.x() - u0.x();
  const double dy = u1.y() - u0.y();
  const double t_delta_x = dx != 0.0 ? 1.0 / std::abs(dx) : inf;
  const double t_delta_y = dy != 0.0 ? 1.0 / std::abs(dy) : inf;
  double t_max_x = dx > 0.0 ? (ix + 1 - u0.x()) / dx : dx < 0.0 ? (u0.x() - ix) / -dx : inf;
  double t_max_y = dy > 0.0 ? (iy + 1 - u0.y()) / dy : dy < 0.0 ? (u0.y() - iy) / -dy : inf;

  auto visit = [&](int cx, int cy) {
    if (cx >= 0 && cy >= 0 && cx < width_ && cy < height_) update(index(cx, cy), miss, model);
  };
  for (int n = nx + ny; n > 0; --n) {
    visit(ix, iy);
    if (nx > 0 && (ny == 0 || t_max_x < t_max_y)) {
      ix += step_x;
      t_max_x += t_delta_x;
      --nx;
    } else {
      iy += step_y;
      t_max_y += t_delta_y;
      --ny;
    }
  }
  // The end cell belongs to the return (or lies beyond the clearing
  // distance); when the grid edge cut the segment it is a crossed cell.
  if (end_clipped) visit(ix, iy);
}

void OccupancyGrid::insertScan(const std::vector<GridRay>& rays, const OccupancyModel& model) {
  if (++scan_ == 0) {  // wrapped after 2^32 scans: forget the old marks
    for (Cell& c : cells_) c.last_scan = 0;
    scan_ = 1;
  }
  // Returns first, so a cell holding a return is occupied for this scan
  // even when the next beam's line of sight grazes it: hits, then misses
  // that skip the cells already in the hit set (Hess et al., "Real-Time Loop
  // Closure in 2D LIDAR SLAM", ICRA 2016, sec. IV on submaps).
  const auto hit = static_cast<float>(model.log_odds_hit);
  const auto miss = static_cast<float>(model.log_odds_miss);
  for (const GridRay& r : rays) {
    if (!r.hit) continue;
    if (auto c = cellOf(r.end)) update(index(c->x(), c->y()), hit, model);
  }
  for (const GridRay& r : rays) traceFree(r.origin, r.end, miss, model);
}

std::vector<std::uint8_t> OccupancyGrid::toPixels(double occupied_threshold,
                                                  double free_threshold) const {
  // p > t  <=>  l > log(t / (1 - t)): compare log-odds, no exp per cell.
  auto logit = [](double t) {
    if (t <= 0.0) return -std::numeric_limits<double>::infinity();
    if (t >= 1.0) return std::numeric_limits<double>::infinity();
    return std::log(t / (1.0 - t));
  };
  const double l_occ = logit(occupied_threshold);
  const double l_free = logit(free_threshold);
  std::vector<std::uint8_t> px(cells_.size());
  for (int iy = 0; iy < height_; ++iy) {
    const int row = height_ - 1 - iy;  // image rows run top (max y) to bottom
    for (int ix = 0; ix < width_; ++ix) {
      const double l = cells_[index(ix, iy)].log_odds;
      px[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
         static_cast<std::size_t>(ix)] = l > l_occ    ? 0
                                         : l < l_free ? 254
                                                      : 205;
    }
  }
  return px;
}

}  // namespace omnimapper::plugins
