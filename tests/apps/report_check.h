// The checks every browser test of a run report makes (report_browser_test,
// report_dataset_test): the page loads in headless Chromium with no console
// error, every plot drew something, the expected plots are there, and every
// number of `omnimapper eval --json` is on the page with the same value.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "browser_test_util.h"
#include "cli_test_util.h"

namespace omnimapper::testing {

inline void flattenNumbers(const nlohmann::json& j, const std::string& path,
                           std::vector<std::pair<std::string, double>>& out) {
  if (j.is_number()) {
    out.emplace_back(path, j.get<double>());
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      flattenNumbers(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
    }
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) {
      flattenNumbers(j[k], path + "[" + std::to_string(k) + "]", out);
    }
  }
}

/// Loads OUT/report.html in Chromium and checks it; `plots` must all be
/// present with content, and when `eval_json` is not empty every one of its
/// numbers must be on the page. Returns the verification object.
inline nlohmann::json checkReportInBrowser(const std::string& chromium,
                                           const std::filesystem::path& html,
                                           const std::filesystem::path& scratch,
                                           const std::vector<std::string>& plots,
                                           const std::string& eval_json) {
  const BrowserPage page = loadInChromium(chromium, html, scratch);
  EXPECT_EQ(page.exit_code, 0) << page.log;
  EXPECT_EQ(consoleErrors(page.log), "") << "console errors in " << html;
  const nlohmann::json& v = page.verification;
  EXPECT_TRUE(v.is_object()) << "no verification block in the DOM of " << html << ":\n"
                             << page.dom.substr(0, 2000);
  if (!v.is_object()) return v;
  EXPECT_TRUE(v.value("ok", false)) << v.dump(1);
  EXPECT_TRUE(v["errors"].empty()) << v["errors"].dump(1);
  EXPECT_TRUE(v["empty_plots"].empty()) << v["empty_plots"].dump();
  for (const std::string& p : plots) {
    if (!v["plots"].contains(p)) {
      ADD_FAILURE() << "plot " << p << " missing; plots: " << v["plots"].dump();
      continue;
    }
    EXPECT_GT(v["plots"][p].get<double>(), 0.0) << p;
  }
  // The SVG is in the page itself, not only drawn by script.
  EXPECT_NE(page.dom.find("<polyline class=\"series\""), std::string::npos);
  if (eval_json.empty()) return v;
  const nlohmann::json expected = nlohmann::json::parse(eval_json, nullptr, false);
  EXPECT_FALSE(expected.is_discarded()) << eval_json;
  std::vector<std::pair<std::string, double>> numbers;
  flattenNumbers(expected, "", numbers);
  EXPECT_GT(numbers.size(), 20u);
  const nlohmann::json& shown = v["numbers"];
  std::size_t in_table = 0;
  for (const auto& [key, value] : numbers) {
    const std::string k = "eval." + key;
    if (!shown.contains(k)) {
      ADD_FAILURE() << k << " (eval --json: " << value << ") is not on the page";
      continue;
    }
    // The exact value behind the cell, and the rounded text a reader sees.
    const double exact = std::strtod(shown[k]["value"].get<std::string>().c_str(), nullptr);
    EXPECT_EQ(exact, value) << k;
    const double text = std::strtod(shown[k]["text"].get<std::string>().c_str(), nullptr);
    EXPECT_NEAR(text, value, 1e-5 * std::abs(value) + 1e-12) << k;
    // The statistics table above the plots shows the same numbers.
    if (shown.contains("accuracy." + key)) {
      ++in_table;
      EXPECT_EQ(shown["accuracy." + key]["value"], shown[k]["value"]) << key;
    }
  }
  EXPECT_EQ(in_table, 28u) << "7 statistics x APE / RPE x translation / rotation";
  return v;
}

/// `omnimapper eval --json OUT/ground_truth.tum OUT/trajectory.tum` (stdout only).
inline std::string evalJsonOf(const std::filesystem::path& out, const std::filesystem::path& log) {
  const int rc = runOmnimapper(
      {"eval", "--json", (out / "ground_truth.tum").string(), (out / "trajectory.tum").string()},
      log);
  EXPECT_EQ(rc, 0) << slurp(log);
  // Notes go to stderr, which runOmnimapper also captures: keep the JSON line.
  const std::string text = slurp(log);
  const std::size_t start = text.find("{\"pairs\"");
  if (start == std::string::npos) return "";
  return text.substr(start, text.find('\n', start) - start);
}

}  // namespace omnimapper::testing
