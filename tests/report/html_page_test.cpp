// HtmlPage: escaping, base64 (RFC 4648 test vectors), the run-length encoded
// canvas data, data-key cells, and a self-contained document (CSP, the two
// scripts, no external reference).
#include "omnimapper/report/html_page.h"

#include <gtest/gtest.h>

namespace omnimapper::report {
namespace {

TEST(HtmlPage, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(HtmlPage, EscapesTextAndAttributes) {
  EXPECT_EQ(escapeHtml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  HtmlPage page("<title>");
  page.heading("A & B", "ab");
  page.paragraph("<script>alert(1)</script>");
  page.table({"k"}, {{HtmlCell{"0.123", "x.y\"", "0.12345678"}}});
  page.preformatted("pre", "a < b");
  const std::string html = page.html();
  EXPECT_NE(html.find("<title>&lt;title&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("<td data-key=\"x.y&quot;\" data-value=\"0.12345678\">0.123</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<pre id=\"pre\">a &lt; b</pre>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#ab\">A &amp; B</a>"), std::string::npos);
}

TEST(HtmlPage, SelfContainedWithVerificationScripts) {
  HtmlPage page("t");
  page.plot("p", "<?xml version=\"1.0\"?>\n<svg></svg>\n", "cap");
  const std::string html = page.html();
  EXPECT_EQ(html.find("<?xml"), std::string::npos) << "the declaration is dropped when inlined";
  EXPECT_NE(html.find("<figure class=\"plot\" data-plot=\"p\">\n<svg></svg>"), std::string::npos);
  EXPECT_NE(html.find("Content-Security-Policy\" content=\"default-src 'none'"), std::string::npos);
  // The error capture comes before any other script; the verification block at the end.
  EXPECT_LT(html.find("__omnimapperErrors = []"), html.find("<title>"));
  EXPECT_LT(html.find("<pre id=\"omnimapper-verification\"></pre>"), html.rfind("<script>"));
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org"))
      << "no URL other than the SVG namespace";
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(HtmlPage, CanvasImageIsRunLengthEncoded) {
  IndexedImage img;
  img.width = 300;
  img.height = 1;
  img.palette = {{255, 255, 255}, {10, 20, 30}};
  img.pixels.assign(300, 0);
  img.pixels[299] = 1;
  HtmlPage page("t");
  page.canvasPlot("cloud", img);
  const std::string html = page.html();
  // 299 zeros: runs (255, 0), (44, 0); then (1, 1).
  EXPECT_NE(html.find(base64(std::string("\xff\x00\x2c\x00\x01\x01", 6))), std::string::npos);
  EXPECT_NE(html.find("&quot;palette&quot;:[[255,255,255],[10,20,30]]"), std::string::npos);
  EXPECT_NE(html.find("<canvas id=\"cloud-canvas\" width=\"300\" height=\"1\""), std::string::npos);
}

TEST(HtmlPage, RoundedNumbers) {
  EXPECT_EQ(roundedNumber(0.0123456789), "0.0123457");
  EXPECT_EQ(roundedNumber(12345678.0, 3), "1.23e+07");
  EXPECT_EQ(roundedNumber(2.0), "2");
}

}  // namespace
}  // namespace omnimapper::report
