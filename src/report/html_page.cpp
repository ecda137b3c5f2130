// HtmlPage: the document skeleton, escaping, base64 and the page's two
// scripts (error capture first in <head>, drawing and verification last in
// <body>). The Content-Security-Policy forbids every network fetch, so a
// page that tried one would log a violation the verification reports.
#include "omnimapper/report/html_page.h"

#include <cstdio>

#include "omnimapper/eval/svg_plot.h"

namespace omnimapper::report {

namespace {

// Runs before anything else: every later error lands in the list.
const char* const kErrorCapture = R"JS(
(function () {
  var errors = window.__omnimapperErrors = [];
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && t.tagName) {
      errors.push('failed to load ' + t.tagName.toLowerCase() + ' ' + (t.id || ''));
    } else {
      errors.push(String(e.message) + (e.filename ? ' (' + e.filename + ':' + e.lineno + ')' : ''));
    }
  }, true);
  window.addEventListener('unhandledrejection', function (e) {
    errors.push('unhandled rejection: ' + String(e.reason));
  });
  document.addEventListener('securitypolicyviolation', function (e) {
    errors.push('blocked by the content security policy: ' + e.blockedURI);
  });
  var consoleError = console.error;
  console.error = function () {
    errors.push(Array.prototype.map.call(arguments, String).join(' '));
    return consoleError.apply(console, arguments);
  };
})();
)JS";

// Paints the canvases, then counts what every plot drew and writes the
// verification block; again on 'load' (images decode asynchronously).
const char* const kVerify = R"JS(
(function () {
  var errors = window.__omnimapperErrors;
  function bytes(b64) {
    var s = atob(b64), a = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) a[i] = s.charCodeAt(i);
    return a;
  }
  document.querySelectorAll('canvas[data-image]').forEach(function (c) {
    try {
      var d = JSON.parse(c.getAttribute('data-image'));
      var runs = bytes(d.runs), w = d.width, h = d.height;
      c.width = w;
      c.height = h;
      var ctx = c.getContext('2d'), img = ctx.createImageData(w, h), px = img.data;
      var p = 0, painted = 0;
      for (var k = 0; k + 1 < runs.length; k += 2) {
        var rgb = d.palette[runs[k + 1]] || [255, 255, 255];
        for (var n = 0; n < runs[k]; ++n, ++p) {
          if (p >= w * h) throw new Error('more pixels than ' + w + 'x' + h);
          px[4 * p] = rgb[0]; px[4 * p + 1] = rgb[1]; px[4 * p + 2] = rgb[2]; px[4 * p + 3] = 255;
          if (runs[k + 1] !== 0) ++painted;
        }
      }
      if (p !== w * h) throw new Error(p + ' pixels decoded, expected ' + w * h);
      ctx.putImageData(img, 0, 0);
      c.setAttribute('data-drawn', String(painted));
    } catch (e) {
      errors.push('canvas ' + c.id + ': ' + e.message);
    }
  });
  function verify() {
    var plots = {}, empty = [];
    document.querySelectorAll('figure.plot').forEach(function (f) {
      var n = 0;
      f.querySelectorAll('svg .series').forEach(function (s) {
        if (s.tagName.toLowerCase() === 'polyline') n += s.points.numberOfItems;
        else n += s.querySelectorAll('line, rect').length;
      });
      f.querySelectorAll('canvas').forEach(function (c) {
        n += Number(c.getAttribute('data-drawn') || 0);
      });
      f.querySelectorAll('img').forEach(function (i) {
        if (i.complete) n += i.naturalWidth * i.naturalHeight;
      });
      var name = f.getAttribute('data-plot');
      plots[name] = n;
      if (n === 0) empty.push(name);
    });
    var numbers = {};
    document.querySelectorAll('[data-key]').forEach(function (e) {
      numbers[e.getAttribute('data-key')] =
          {value: e.getAttribute('data-value'), text: e.textContent};
    });
    var result = {errors: errors.slice(), plots: plots, empty_plots: empty, numbers: numbers,
                  ok: errors.length === 0 && empty.length === 0};
    var text = JSON.stringify(result);
    document.getElementById('omnimapper-verification').textContent = text;
    console.log('omnimapper-verification ' + text);
  }
  verify();
  window.addEventListener('load', verify);
})();
)JS";

const char* const kStyle = R"CSS(
body { font-family: sans-serif; margin: 0 auto; max-width: 1100px; padding: 0 16px; color: #222; }
h1 { font-size: 1.5em; } h2 { margin-top: 2em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: left; font-size: 0.9em; }
td[data-key] { text-align: right; font-variant-numeric: tabular-nums; }
figure.plot { display: inline-block; margin: 8px; vertical-align: top; }
figure.plot svg, figure.plot img, figure.plot canvas { max-width: 100%; height: auto;
  border: 1px solid #eee; image-rendering: pixelated; }
figcaption { font-size: 0.85em; color: #555; max-width: 640px; }
pre { background: #f6f6f6; padding: 8px; overflow-x: auto; font-size: 0.85em; }
nav a { margin-right: 1em; }
#omnimapper-verification { display: none; }
)CSS";

std::string attr(const std::string& s) { return escapeHtml(s); }

std::string stripXmlDeclaration(const std::string& svg) {
  if (svg.rfind("<?xml", 0) != 0) return svg;
  const std::size_t end = svg.find("?>");
  if (end == std::string::npos) return svg;
  std::size_t start = end + 2;
  while (start < svg.size() && (svg[start] == '\n' || svg[start] == '\r')) ++start;
  return svg.substr(start);
}

std::string caption(const std::string& text) {
  return text.empty() ? std::string() : "<figcaption>" + escapeHtml(text) + "</figcaption>";
}

}  // namespace

std::string escapeHtml(const std::string& text) { return eval::escapeXml(text); }

std::string base64(const std::string& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[k]) << 16 |
                       static_cast<unsigned char>(bytes[k + 1]) << 8 |
                       static_cast<unsigned char>(bytes[k + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (k < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[k]) << 16;
    if (k + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[k + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += k + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string roundedNumber(double v, int significant) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*g", significant, v);
  return buf;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::heading(const std::string& text, const std::string& anchor) {
  body_ += "<h2 id=\"" + attr(anchor) + "\">" + escapeHtml(text) + "</h2>\n";
  contents_.emplace_back(anchor, text);
}

void HtmlPage::paragraph(const std::string& text) { body_ += "<p>" + escapeHtml(text) + "</p>\n"; }

void HtmlPage::plot(const std::string& name, const std::string& svg, const std::string& text) {
  body_ += "<figure class=\"plot\" data-plot=\"" + attr(name) + "\">\n" + stripXmlDeclaration(svg) +
           caption(text) + "</figure>\n";
}

void HtmlPage::canvasPlot(const std::string& name, const IndexedImage& image,
                          const std::string& text) {
  // Runs of (length 1..255, palette index) pairs.
  std::string runs;
  const std::size_t n = image.pixels.size();
  for (std::size_t k = 0; k < n;) {
    std::size_t len = 1;
    while (k + len < n && len < 255 && image.pixels[k + len] == image.pixels[k]) ++len;
    runs += static_cast<char>(len);
    runs += static_cast<char>(image.pixels[k]);
    k += len;
  }
  std::string palette = "[";
  for (std::size_t k = 0; k < image.palette.size(); ++k) {
    const auto& c = image.palette[k];
    palette += (k ? ",[" : "[") + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," +
               std::to_string(c[2]) + "]";
  }
  palette += "]";
  const std::string data = "{\"width\":" + std::to_string(image.width) +
                           ",\"height\":" + std::to_string(image.height) +
                           ",\"palette\":" + palette + ",\"runs\":\"" + base64(runs) + "\"}";
  body_ += "<figure class=\"plot\" data-plot=\"" + attr(name) + "\">\n<canvas id=\"" + attr(name) +
           "-canvas\" width=\"" + std::to_string(image.width) + "\" height=\"" +
           std::to_string(image.height) + "\" data-image=\"" + attr(data) + "\"></canvas>" +
           caption(text) + "</figure>\n";
}

void HtmlPage::image(const std::string& name, const std::string& data_uri,
                     const std::string& text) {
  body_ += "<figure class=\"plot\" data-plot=\"" + attr(name) + "\">\n<img id=\"" + attr(name) +
           "-image\" alt=\"" + attr(name) + "\" src=\"" + attr(data_uri) + "\">" + caption(text) +
           "</figure>\n";
}

void HtmlPage::table(const std::vector<std::string>& header,
                     const std::vector<std::vector<HtmlCell>>& rows) {
  body_ += "<table>\n";
  if (!header.empty()) {
    body_ += "<tr>";
    for (const std::string& h : header) body_ += "<th>" + escapeHtml(h) + "</th>";
    body_ += "</tr>\n";
  }
  for (const auto& row : rows) {
    body_ += "<tr>";
    for (const HtmlCell& c : row) {
      if (c.key.empty()) {
        body_ += "<td>" + escapeHtml(c.text) + "</td>";
      } else {
        body_ += "<td data-key=\"" + attr(c.key) + "\" data-value=\"" +
                 attr(c.value.empty() ? c.text : c.value) + "\">" + escapeHtml(c.text) + "</td>";
      }
    }
    body_ += "</tr>\n";
  }
  body_ += "</table>\n";
}

void HtmlPage::preformatted(const std::string& id, const std::string& text) {
  body_ += "<pre id=\"" + attr(id) + "\">" + escapeHtml(text) + "</pre>\n";
}

void HtmlPage::raw(const std::string& html) { body_ += html; }

std::string HtmlPage::html() const {
  std::string o;
  o += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  o += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
       "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n";
  o += "<script>" + std::string(kErrorCapture) + "</script>\n";
  o +=
      "<title>" + escapeHtml(title_) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  o += "<h1>" + escapeHtml(title_) + "</h1>\n";
  if (!contents_.empty()) {
    o += "<nav>";
    for (const auto& [anchor, text] : contents_) {
      o += "<a href=\"#" + attr(anchor) + "\">" + escapeHtml(text) + "</a>";
    }
    o += "</nav>\n";
  }
  o += body_;
  o += "<pre id=\"omnimapper-verification\"></pre>\n";
  o += "<script>" + std::string(kVerify) + "</script>\n</body>\n</html>\n";
  return o;
}

}  // namespace omnimapper::report
