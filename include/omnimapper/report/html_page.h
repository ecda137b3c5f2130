// HtmlPage: one self-contained HTML document (inline CSS, SVG and JS, nothing
// fetched from the network) built section by section -- the page behind the
// run report (run_report.h) and the comparison report (runner::runCompare).
//
//   HtmlPage page("OmniMapper run report");
//   page.heading("Trajectory", "trajectory");
//   page.plot("trajectory", svg);                 // an inline <svg> (eval::svgLinePlot)
//   page.table({"metric", "value"}, rows);        // cells may carry a data-key / data-value
//   page.preformatted("config", yaml_text);
//   std::string html = page.html();
//
// Verification (what the headless-browser test reads): the page's script
// collects every script error, unhandled rejection, console.error call and
// failed resource load from the first line of <head> on, and at the end of
// <body> writes one JSON object into <pre id="omnimapper-verification">:
//   {"errors": [...], "plots": {name: drawn elements}, "empty_plots": [...],
//    "numbers": {key: {"value": "...", "text": "..."}}, "ok": bool}
// A plot counts the marks it draws: points of its class="series" polylines,
// lines and rects of its series groups, pixels painted by a canvas (its
// data-drawn attribute). ok is true when there is no error and no plot is
// empty. The same object is printed with console.log("omnimapper-verification ...").
//
// Text is HTML-escaped by every method except raw(). Threads: a plain value.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace omnimapper::report {

/// One table cell. With `key` set the cell carries data-key / data-value
/// attributes, so that a test (or a script) can read the exact number behind
/// the rounded `text`.
struct HtmlCell {
  std::string text;
  std::string key;    ///< e.g. "ape.rmse"; empty: a plain cell
  std::string value;  ///< the exact value (JSON number text); empty: text
};

/// A palette image: pixels[y * width + x] indexes `palette` (RGB); index 0
/// is the background (drawn white, not counted as painted). Row 0 is the top.
struct IndexedImage {
  int width = 0;
  int height = 0;
  std::vector<std::array<std::uint8_t, 3>> palette;
  std::vector<std::uint8_t> pixels;
};

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  /// A section heading (<h2>); `anchor` becomes its id and a link in the contents.
  void heading(const std::string& text, const std::string& anchor);
  void paragraph(const std::string& text);
  /// An inline SVG document (an XML declaration at its start is dropped) in a
  /// <figure class="plot" data-plot="name">; `name` must be unique in the page.
  void plot(const std::string& name, const std::string& svg, const std::string& caption = "");
  /// A <canvas> the page's script paints from `image` (sent run-length
  /// encoded: sparse map views stay small); counted as a plot.
  void canvasPlot(const std::string& name, const IndexedImage& image,
                  const std::string& caption = "");
  /// An <img> with a data: URI (e.g. "data:image/png;base64,...").
  void image(const std::string& name, const std::string& data_uri, const std::string& caption);
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<HtmlCell>>& rows);
  void preformatted(const std::string& id, const std::string& text);
  /// HTML inserted as it is (the caller escapes).
  void raw(const std::string& html);

  /// The complete document.
  std::string html() const;

 private:
  std::string title_;
  std::string body_;
  std::vector<std::pair<std::string, std::string>> contents_;  ///< anchor, heading
};

/// `text` with &, <, >, " and ' replaced by entities.
std::string escapeHtml(const std::string& text);

/// RFC 4648 base64 of `bytes`.
std::string base64(const std::string& bytes);

/// `v` with `significant` significant digits (%.*g), for display.
std::string roundedNumber(double v, int significant = 6);

}  // namespace omnimapper::report
