// The end-of-run summary and the peak-memory probe.
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "omnimapper/runner/run_mapping.h"

namespace omnimapper::runner {

std::optional<std::size_t> peakResidentKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream is(line.substr(6));
    std::size_t kb = 0;
    if (is >> kb) return kb;
  }
  return std::nullopt;
}

bool resetPeakResident() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string bytes(double b) {
  const char* units[] = {"B", "kB", "MiB", "GiB"};
  int u = 0;
  while (b >= 1024.0 && u < 3) {
    b /= 1024.0;
    ++u;
  }
  return fixed(b, u == 0 ? 0 : 1) + " " + units[u];
}

// "a 3, b 1" (name then count), or with count_first "3 a, 1 b".
std::string countList(const std::map<std::string, std::size_t>& counts, bool count_first) {
  std::string out;
  for (const auto& [name, n] : counts) {
    out += (out.empty() ? "" : ", ") +
           (count_first ? std::to_string(n) + " " + name : name + " " + std::to_string(n));
  }
  return out;
}

std::string statusText(const RunSummary& s) {
  if (!s.status.ok()) {
    return "error: " + s.status.message() + " (outputs written with the data so far)";
  }
  if (s.interrupted) return "interrupted; everything read so far was optimised and written";
  return "ok";
}

std::string memoryText(const RunSummary& s) {
  return (s.peak_memory_kb ? bytes(static_cast<double>(*s.peak_memory_kb) * 1024.0) + " (VmHWM)"
                           : std::string("unknown")) +
         ", raw data peak " + bytes(static_cast<double>(s.raw_peak_bytes)) +
         (s.budget_refusals ? ", " + std::to_string(s.budget_refusals) + " budget refusals"
                            : std::string());
}

using Row = std::function<void(const char* label, const std::string& value)>;

// The "ground truth:" row and, with loops or revisits, "loops vs truth:".
void groundTruthRows(const RunSummary& s, const Row& row) {
  if (!s.ground_truth) {
    if (!s.ground_truth_error.empty()) {
      row("ground truth:", "not evaluated: " + s.ground_truth_error);
    }
    return;
  }
  const RunSummary::GroundTruthReport& g = *s.ground_truth;
  row("ground truth:", "ATE " + fixed(g.ate_rmse_m, 4) + " m (SE(3)-aligned, " +
                           std::to_string(g.pairs) + " poses), RPE " + fixed(g.rpe_rmse_m, 4) +
                           " m / " + fixed(g.rpe_rot_deg, 3) + " deg per pose; " +
                           g.written.filename().string());
  if (g.loops + g.revisits > 0) {
    row("loops vs truth:",
        std::to_string(g.loop_true_positives) + " of " + std::to_string(g.loops) +
            " loops within 0.5 m / 2 deg (precision), " + std::to_string(g.revisits_found) +
            " of " + std::to_string(g.revisits) + " revisits closed (recall)");
  }
}

}  // namespace

std::string formatSummary(const RunSummary& s) {
  std::ostringstream os;
  const Row row = [&os](const char* label, const std::string& value) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "  %-19s", label);
    os << buf << value << "\n";
  };
  os << "run summary\n";
  row("status:", statusText(s));
  const double span = core::secondsBetween(s.dataset_time.start, s.dataset_time.end);
  row("elements:", std::to_string(s.elements_read) + " read, " +
                       std::to_string(s.elements_dispatched) + " to plugins" +
                       (s.element_errors ? ", " + std::to_string(s.element_errors) + " rejected"
                                         : std::string()));
  if (!s.input_skipped.empty()) {
    row("input skipped:", countList(s.input_skipped, true) + " (dataset.error_policy)");
  }
  row("dataset time:", fixed(s.dataset_time.start.toSeconds(), 3) + " .. " +
                           fixed(s.dataset_time.end.toSeconds(), 3) + " s (" + fixed(span, 1) +
                           " s)");
  row("poses:", std::to_string(s.poses));
  const std::string by_plugin = countList(s.factors_by_plugin, false);
  row("factors:", std::to_string(s.factors) + (by_plugin.empty() ? "" : " (" + by_plugin + ")"));
  row("loop closures:", std::to_string(s.loop_closures));
  if (s.poses_unconnected > 0) {
    row("tracking lost:", std::to_string(s.poses_unconnected) + " of " + std::to_string(s.poses) +
                              " poses not connected to the first pose by any measurement "
                              "(held by null-motion links only; their estimates are guesses)");
  }
  if (!s.landmarks.empty()) {
    std::size_t total = 0;
    for (const auto& entry : s.landmarks) total += entry.second;
    row("landmarks:", std::to_string(total) + " (" + countList(s.landmarks, false) + ")");
  }
  row("final chi2:", fixed(s.final_chi2, 3));
  row("optimisation time:", fixed(s.optimisation_time_s, 3) + " s (" +
                                std::to_string(s.mapper.commits) + " optimisations)");
  row("wall time:", fixed(s.wall_time_s, 3) + " s");
  row("peak memory:", memoryText(s));
  if (s.mapper.source_timeouts + s.mapper.invalid_source_answers + s.mapper.factors_rejected > 0) {
    row("warnings:", std::to_string(s.mapper.source_timeouts) + " source timeouts, " +
                         std::to_string(s.mapper.invalid_source_answers) +
                         " invalid source answers, " + std::to_string(s.mapper.factors_rejected) +
                         " factors refused");
  }
  groundTruthRows(s, row);
  row("outputs:", s.output_dir.string());
  return os.str();
}

}  // namespace omnimapper::runner
