// topView: binning a cloud into a height map. Heights are clipped to the 1st
// and 99th percentile before colouring, so a few stray points far above or
// below the map do not flatten every other colour.
#include "top_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omnimapper/eval/statistics.h"

namespace omnimapper::report::detail {

namespace {

constexpr int kColours = 64;

// A blue -> green -> yellow ramp (t in [0, 1]), piecewise linear.
std::array<std::uint8_t, 3> ramp(double t) {
  const double r = t < 0.5 ? 0.1 : 0.1 + 1.7 * (t - 0.5);
  const double g = 0.2 + 0.7 * t;
  const double b = t < 0.5 ? 0.8 - 0.6 * t : 0.5 - 0.8 * (t - 0.5);
  auto byte = [](double v) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
  };
  return {byte(r), byte(g), byte(b)};
}

}  // namespace

TopView topView(const std::vector<Eigen::Vector3d>& points, int max_pixels) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  std::vector<double> z;
  z.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
    z.push_back(p.z());
  }
  TopView view;
  view.z_min = eval::percentile(z, 0.01);
  view.z_max = eval::percentile(z, 0.99);
  const double extent = std::max({x1 - x0, y1 - y0, 1e-3});
  view.cell_m = extent / max_pixels;
  const int w = std::max(1, static_cast<int>(std::ceil((x1 - x0) / view.cell_m - 1e-9)));
  const int h = std::max(1, static_cast<int>(std::ceil((y1 - y0) / view.cell_m - 1e-9)));
  std::vector<double> top(static_cast<std::size_t>(w) * h,
                          -std::numeric_limits<double>::infinity());
  for (const Eigen::Vector3d& p : points) {
    const int cx = std::min(w - 1, static_cast<int>((p.x() - x0) / view.cell_m));
    const int cy = std::min(h - 1, static_cast<int>((y1 - p.y()) / view.cell_m));
    double& cell = top[static_cast<std::size_t>(cy) * w + cx];
    cell = std::max(cell, p.z());
  }
  IndexedImage& img = view.image;
  img.width = w;
  img.height = h;
  img.palette.push_back({255, 255, 255});
  for (int k = 0; k < kColours; ++k) img.palette.push_back(ramp(k / (kColours - 1.0)));
  img.pixels.assign(top.size(), 0);
  const double span = std::max(view.z_max - view.z_min, 1e-6);
  for (std::size_t k = 0; k < top.size(); ++k) {
    if (!std::isfinite(top[k])) continue;
    const double t = std::clamp((top[k] - view.z_min) / span, 0.0, 1.0);
    img.pixels[k] = static_cast<std::uint8_t>(1 + std::lround(t * (kColours - 1)));
  }
  return view;
}

}  // namespace omnimapper::report::detail
