// Tests of omnimapper/eval/svg_plot.h: the output is a standalone SVG document
// with one polyline per series holding every finite point, escaped text, and
// sane output for degenerate input.
#include "omnimapper/eval/svg_plot.h"

#include <gtest/gtest.h>

#include <limits>

namespace omnimapper::eval {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(SvgPlotTest, DocumentWithSeriesAndEscapedText) {
  PlotSeries a{"gt & truth", "#000", {{0, 0}, {1, 1}, {2, 0}}};
  PlotSeries b{
      "est <1>", "red", {{0, 0.1}, {std::numeric_limits<double>::quiet_NaN(), 1}, {2, 0.1}}};
  PlotOptions o;
  o.title = "A & B";
  const std::string svg = svgLinePlot({a, b}, o);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>\n"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 2u);
  EXPECT_NE(svg.find("A &amp; B"), std::string::npos);
  EXPECT_NE(svg.find("est &lt;1&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("A & B"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  // Three points, then two (the NaN is dropped): 5 "x,y " pairs in the polylines.
  const std::size_t first = svg.find("points=\"");
  const std::size_t second = svg.find("points=\"", first + 1);
  EXPECT_EQ(count(svg.substr(first, svg.find('"', first + 8) - first), ","), 3u);
  EXPECT_EQ(count(svg.substr(second, svg.find('"', second + 8) - second), ","), 2u);
}

TEST(SvgPlotTest, DegenerateInputStillGivesADocument) {
  const std::string empty = svgLinePlot({}, PlotOptions());
  EXPECT_NE(empty.find("</svg>"), std::string::npos);
  const std::string one = svgLinePlot({{"p", "blue", {{5, 5}}}}, PlotOptions());
  EXPECT_NE(one.find("<polyline"), std::string::npos);
  EXPECT_EQ(one.find("nan"), std::string::npos);
  EXPECT_EQ(one.find("inf"), std::string::npos);
}

TEST(SvgPlotTest, TrajectoryAndErrorPlots) {
  std::vector<core::Pose3> gt, est;
  std::vector<core::Timestamp> stamps;
  std::vector<double> err;
  for (int i = 0; i < 10; ++i) {
    gt.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, i * i, 0));
    est.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, i * i + 0.5, 0));
    stamps.push_back(core::Timestamp::fromSeconds(100 + i));
    err.push_back(0.1 * i);
  }
  const std::string traj = trajectoryPlotSvg(gt, est, "xy");
  EXPECT_EQ(count(traj, "<polyline"), 2u);
  EXPECT_NE(traj.find("x (m)"), std::string::npos);
  const std::string e = errorPlotSvg(stamps, err, "APE", "APE (m)");
  EXPECT_EQ(count(e, "<polyline"), 1u);
  EXPECT_NE(e.find("time since start (s)"), std::string::npos);
}

TEST(SvgPlotTest, SegmentsBarsAndInlineIds) {
  PlotSeries loops{"loops", "red", {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {9, 9}},
                   PlotStyle::kSegments, 0.0};  // the odd last point has no partner
  PlotSeries bars{"hist", "blue", {{0.5, 3}, {1.5, 0}, {2.5, 7}}, PlotStyle::kBars, 0.9};
  PlotOptions o;
  o.id = "p1";
  o.xml_declaration = false;
  const std::string svg = svgLinePlot({loops, bars}, o);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << "no XML declaration when inlined";
  EXPECT_NE(svg.find("<clipPath id=\"p1-area\">"), std::string::npos);
  EXPECT_EQ(count(svg, "url(#p1-area)"), 2u);
  EXPECT_EQ(count(svg, "<g class=\"series\""), 2u);
  EXPECT_EQ(count(svg, "stroke=\"red\" stroke-width=\"1\""), 2u);  // two segments
  EXPECT_EQ(count(svg, "fill=\"blue\""), 3u);                       // three bars
  EXPECT_EQ(count(svg, "<polyline"), 0u);
  // The bars stand on y = 0: the zero-height bar has height 0.
  EXPECT_NE(svg.find("height=\"0.00\" fill=\"blue\""), std::string::npos);
}

}  // namespace
}  // namespace omnimapper::eval
