// Minimal SVG line plots (no dependencies): the xy view of trajectories and
// errors over time. The output is a complete, standalone SVG document.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::eval {

/// How a series is drawn.
enum class PlotStyle {
  kLine,      ///< one polyline through the points
  kSegments,  ///< points (0,1), (2,3), ... as separate line segments (e.g. loop closures)
  kBars,      ///< a bar from y = 0 to each point, PlotSeries::bar_width wide (histograms)
};

struct PlotSeries {
  std::string label;
  std::string color;  ///< any SVG colour, e.g. "#1f77b4"
  std::vector<Eigen::Vector2d> points;
  PlotStyle style = PlotStyle::kLine;
  double bar_width = 0.0;  ///< kBars: width in x units (> 0)
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;  ///< one unit is as long on both axes (maps)
  int width = 800;            ///< pixels
  int height = 600;
  /// Prefix of the ids inside the document (its clip path), so that several
  /// plots can be inlined in one HTML page; must be a valid XML id.
  std::string id = "plot";
  /// true: starts with an XML declaration (an .svg file); false: the bare
  /// <svg> element, for inlining in HTML.
  bool xml_declaration = true;
};

/// Every series (PlotStyle) with axes, ticks, labels and a legend. Non-finite
/// points are skipped; an empty plot is still a valid document. Bars always
/// include y = 0 in the range. Each series is one element with
/// class="series" (a <polyline>, or a <g> of lines / rects).
std::string svgLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

/// `text` with &, <, >, " and ' replaced by entities (XML and HTML text and attributes).
std::string escapeXml(const std::string& text);

/// The xy projection of the ground truth and the (aligned) estimate, in metres.
std::string trajectoryPlotSvg(const std::vector<core::Pose3>& gt,
                              const std::vector<core::Pose3>& est, const std::string& title);

/// errors[i] at stamps[i], with time in seconds from the first stamp.
std::string errorPlotSvg(const std::vector<core::Timestamp>& stamps,
                         const std::vector<double>& errors, const std::string& title,
                         const std::string& y_label);

}  // namespace omnimapper::eval
