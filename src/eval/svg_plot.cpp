#include "omnimapper/eval/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace omnimapper::eval {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

std::string tickLabel(double v, double step) {
  char buf[32];
  // Enough decimals to tell neighbouring ticks apart.
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof(buf), "%.*f", std::min(decimals, 9), v);
  return buf;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks.
double niceStep(double range, int target) {
  if (!(range > 0.0)) {
    return 1.0;
  }
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

}  // namespace

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

// The plot area (pixels: left/top corner, width, height) and the data window
// [x0, x1] x [y0, y1] it shows; X/Y map data to pixels (y grows upwards).
struct PlotFrame {
  double left = 80, right = 20, top = 40, bottom = 60;
  double w = 0, h = 0, pw = 0, ph = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double sx = 1, sy = 1;
  double X(double x) const { return left + (x - x0) * sx; }
  double Y(double y) const { return top + ph - (y - y0) * sy; }
};

// The window around every finite point (bars include their width and 0), 3%
// padding so lines do not touch the frame; with equal_aspect one scale for both axes.
PlotFrame fitFrame(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  PlotFrame f;
  f.w = std::max(200, options.width);
  f.h = std::max(150, options.height);
  f.pw = f.w - f.left - f.right;
  f.ph = f.h - f.top - f.bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    const double half_bar = s.style == PlotStyle::kBars ? 0.5 * std::abs(s.bar_width) : 0.0;
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) {
        continue;
      }
      x0 = std::min(x0, p.x() - half_bar);
      x1 = std::max(x1, p.x() + half_bar);
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
      if (s.style == PlotStyle::kBars) {
        y0 = std::min(y0, 0.0);
        y1 = std::max(y1, 0.0);
      }
    }
  }
  if (!(x0 <= x1)) {
    x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // no finite point
  }
  if (x1 - x0 <= 0) {
    x0 -= 0.5, x1 += 0.5;
  }
  if (y1 - y0 <= 0) {
    y0 -= 0.5, y1 += 0.5;
  }
  const double px = 0.03 * (x1 - x0), py = 0.03 * (y1 - y0);
  x0 -= px, x1 += px, y0 -= py, y1 += py;
  double sx = f.pw / (x1 - x0), sy = f.ph / (y1 - y0);
  if (options.equal_aspect) {
    // The same scale on both axes; centre the data in the other direction.
    const double s = std::min(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    x0 = cx - 0.5 * f.pw / s, x1 = cx + 0.5 * f.pw / s;
    y0 = cy - 0.5 * f.ph / s, y1 = cy + 0.5 * f.ph / s;
    sx = sy = s;
  }
  f.x0 = x0, f.x1 = x1, f.y0 = y0, f.y1 = y1, f.sx = sx, f.sy = sy;
  return f;
}

// Grid lines and tick labels at nice steps, the frame, the axis labels.
void appendAxes(const PlotFrame& f, const PlotOptions& options, std::string& o) {
  const double xs = niceStep(f.x1 - f.x0, 8), ys = niceStep(f.y1 - f.y0, 6);
  for (int k = 0; k < 50; ++k) {
    const double t = (std::ceil(f.x0 / xs) + k) * xs;
    if (t > f.x1 + 1e-9 * xs) {
      break;
    }
    o += "<line x1=\"" + num(f.X(t)) + "\" y1=\"" + num(f.top) + "\" x2=\"" + num(f.X(t)) +
         "\" y2=\"" + num(f.top + f.ph) + "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + num(f.X(t)) + "\" y=\"" + num(f.top + f.ph + 18) +
         "\" text-anchor=\"middle\" font-size=\"11\">" + tickLabel(t, xs) + "</text>\n";
  }
  for (int k = 0; k < 50; ++k) {
    const double t = (std::ceil(f.y0 / ys) + k) * ys;
    if (t > f.y1 + 1e-9 * ys) {
      break;
    }
    o += "<line x1=\"" + num(f.left) + "\" y1=\"" + num(f.Y(t)) + "\" x2=\"" + num(f.left + f.pw) +
         "\" y2=\"" + num(f.Y(t)) + "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + num(f.left - 6) + "\" y=\"" + num(f.Y(t) + 4) +
         "\" text-anchor=\"end\" font-size=\"11\">" + tickLabel(t, ys) + "</text>\n";
  }
  o += "<rect x=\"" + num(f.left) + "\" y=\"" + num(f.top) + "\" width=\"" + num(f.pw) +
       "\" height=\"" + num(f.ph) + "\" fill=\"none\" stroke=\"black\"/>\n";
  o += "<text x=\"" + num(f.left + f.pw / 2) + "\" y=\"" + num(f.h - 16) +
       "\" text-anchor=\"middle\" font-size=\"13\">" + escapeXml(options.x_label) + "</text>\n";
  o += "<text transform=\"translate(18 " + num(f.top + f.ph / 2) +
       ") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">" + escapeXml(options.y_label) +
       "</text>\n";
}

// One series, clipped to the plot area (clip path `clip`); non-finite points are skipped.
void appendSeries(const PlotFrame& f, const PlotSeries& s, const std::string& clip,
                  std::string& o) {
  const std::string colour = escapeXml(s.color);
  if (s.style == PlotStyle::kLine) {
    std::string pts;
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) {
        continue;
      }
      pts += num(f.X(p.x())) + "," + num(f.Y(p.y())) + " ";
    }
    o += "<polyline class=\"series\" clip-path=\"url(#" + clip + ")\" fill=\"none\" stroke=\"" +
         colour + "\" stroke-width=\"1.5\" points=\"" + pts + "\"/>\n";
    return;
  }
  o += "<g class=\"series\" clip-path=\"url(#" + clip + ")\">\n";
  if (s.style == PlotStyle::kSegments) {
    for (std::size_t k = 0; k + 1 < s.points.size(); k += 2) {
      const Eigen::Vector2d& a = s.points[k];
      const Eigen::Vector2d& b = s.points[k + 1];
      if (!a.allFinite() || !b.allFinite()) {
        continue;
      }
      o += "<line x1=\"" + num(f.X(a.x())) + "\" y1=\"" + num(f.Y(a.y())) + "\" x2=\"" +
           num(f.X(b.x())) + "\" y2=\"" + num(f.Y(b.y())) + "\" stroke=\"" + colour +
           "\" stroke-width=\"1\"/>\n";
    }
  } else {
    const double bw = std::abs(s.bar_width) * f.sx;
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) {
        continue;
      }
      const double ya = f.Y(std::max(p.y(), 0.0)), yb = f.Y(std::min(p.y(), 0.0));
      o += "<rect x=\"" + num(f.X(p.x()) - 0.5 * bw) + "\" y=\"" + num(ya) + "\" width=\"" +
           num(bw) + "\" height=\"" + num(yb - ya) + "\" fill=\"" + colour +
           "\" fill-opacity=\"0.8\"/>\n";
    }
  }
  o += "</g>\n";
}

void appendLegend(const PlotFrame& f, const std::vector<PlotSeries>& series, std::string& o) {
  double ly = f.top + 16;
  for (const PlotSeries& s : series) {
    o += "<line x1=\"" + num(f.left + 10) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" +
         num(f.left + 34) + "\" y2=\"" + num(ly - 4) + "\" stroke=\"" + escapeXml(s.color) +
         "\" stroke-width=\"2\"/>\n";
    o += "<text x=\"" + num(f.left + 40) + "\" y=\"" + num(ly) + "\" font-size=\"12\">" +
         escapeXml(s.label) + "</text>\n";
    ly += 16;
  }
}

}  // namespace

std::string svgLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  const PlotFrame f = fitFrame(series, options);
  std::string o;
  if (options.xml_declaration) {
    o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  }
  const std::string clip = escapeXml(options.id) + "-area";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(f.w) + "\" height=\"" + num(f.h) +
       "\" viewBox=\"0 0 " + num(f.w) + " " + num(f.h) + "\" font-family=\"sans-serif\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<text x=\"" + num(f.w / 2) + "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">" +
       escapeXml(options.title) + "</text>\n";
  appendAxes(f, options, o);
  o += "<clipPath id=\"" + clip + "\"><rect x=\"" + num(f.left) + "\" y=\"" + num(f.top) +
       "\" width=\"" + num(f.pw) + "\" height=\"" + num(f.ph) + "\"/></clipPath>\n";
  for (const PlotSeries& s : series) appendSeries(f, s, clip, o);
  appendLegend(f, series, o);
  o += "</svg>\n";
  return o;
}

std::string trajectoryPlotSvg(const std::vector<core::Pose3>& gt,
                              const std::vector<core::Pose3>& est, const std::string& title) {
  PlotSeries g{"ground truth", "#444444", {}}, e{"estimate", "#1f77b4", {}};
  for (const core::Pose3& p : gt) {
    g.points.emplace_back(p.translation().x(), p.translation().y());
  }
  for (const core::Pose3& p : est) {
    e.points.emplace_back(p.translation().x(), p.translation().y());
  }
  PlotOptions o;
  o.title = title;
  o.x_label = "x (m)";
  o.y_label = "y (m)";
  o.equal_aspect = true;
  return svgLinePlot({g, e}, o);
}

std::string errorPlotSvg(const std::vector<core::Timestamp>& stamps,
                         const std::vector<double>& errors, const std::string& title,
                         const std::string& y_label) {
  PlotSeries s{y_label, "#d62728", {}};
  const std::size_t n = std::min(stamps.size(), errors.size());
  for (std::size_t i = 0; i < n; ++i) {
    s.points.emplace_back(core::secondsBetween(stamps.front(), stamps[i]), errors[i]);
  }
  PlotOptions o;
  o.title = title;
  o.x_label = "time since start (s)";
  o.y_label = y_label;
  return svgLinePlot({s}, o);
}

}  // namespace omnimapper::eval
