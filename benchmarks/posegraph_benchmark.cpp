// posegraph_benchmark: runs `omnimapper optimize --json` on every pose graph
// of ../shared/data/posegraph in batch and incremental mode, prints a Markdown
// table and rewrites the "Pose-graph optimisation" section of
// docs/benchmarks.md. A benchmark, not a test: it asserts nothing.
//
//   build/benchmarks/posegraph_benchmark [--data DIR] [--doc docs/benchmarks.md] [--runs N]
//
// Batch runs use the command's defaults (auto initial guess: the chordal
// relaxation when its chi2 is lower; relative-decrease stop 1e-4), plus the
// old behaviour (`--init file --function-tolerance 1e-9`) on two graphs for
// comparison. Times are medians over --runs process runs (default 3).
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Case {
  std::string file;
  std::string batch_args;        // extra arguments of the batch run
  std::string incremental_args;  // extra arguments of the incremental run ("" = skip)
};

// The graphs of REFERENCE.md and the edges-only ones. Incremental runs on the
// graphs with iSAM2 references in issue 15 (M3500, sphere2500, city10000),
// torus3D (issue 15's < 30 s bar) and the small ones.
const std::vector<Case> kCases = {
    {"intel.g2o", "", "--mode incremental"},
    {"M3500.g2o", "", "--mode incremental"},
    {"M3500a.g2o", "", ""},
    {"M3500b.g2o", "", ""},
    {"MIT.g2o", "", "--mode incremental"},
    {"INTEL_carlone.g2o", "", ""},
    {"city10000.g2o", "", "--mode incremental"},
    {"parking-garage.g2o", "", ""},
    {"parking-garage.g2o", "--init file --function-tolerance 1e-9", ""},
    {"smallGrid3D.g2o", "", "--mode incremental"},
    {"tinyGrid3D.g2o", "", "--mode incremental"},
    {"sphere2500.g2o", "", "--mode incremental"},
    {"sphere_bignoise_vertex3.g2o", "", ""},
    {"torus3D.g2o", "", "--mode incremental"},
    {"torus3D.g2o", "--init file --function-tolerance 1e-9", ""},
    {"manhattan.g2o", "", ""},
    {"CSAIL.g2o", "", ""},
    {"kitti_00.g2o", "", ""},
    {"kitti_05.g2o", "", ""},
    {"CSAIL_P_toro.graph", "", ""},
    {"FR079_P_toro.graph", "", ""},
};

std::optional<std::string> run(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return std::nullopt;
  while (fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
  if (pclose(pipe) != 0) return std::nullopt;
  return out;
}

// The number after "key": in a flat JSON object (our own output format).
double number(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\":");
  if (pos == std::string::npos) return -1.0;
  return std::strtod(json.c_str() + pos + key.size() + 3, nullptr);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

// The medians of `runs` `omnimapper optimize --json` calls on one graph.
struct Measured {
  std::string last;  // the last run's JSON
  double total = 0, opt = 0, median_ms = 0, p95 = 0, max = 0;
};

std::optional<Measured> measure(const std::string& cli, const std::filesystem::path& path,
                                const std::string& extra, int runs) {
  std::vector<double> total, opt, median_ms, p95, mx;
  Measured m;
  for (int r = 0; r < runs; ++r) {
    auto out = run(cli + " optimize '" + path.string() + "' --json " + extra + " 2>&1");
    if (!out) return std::nullopt;
    m.last = *out;
    total.push_back(number(m.last, "total_time_s"));
    opt.push_back(number(m.last, "time_s"));
    median_ms.push_back(number(m.last, "median"));
    p95.push_back(number(m.last, "p95"));
    mx.push_back(number(m.last, "max"));
  }
  m.total = median(total);
  m.opt = median(opt);
  m.median_ms = median(median_ms);
  m.p95 = median(p95);
  m.max = median(mx);
  return m;
}

std::string batchRow(const std::string& file, const std::string& extra, const Measured& m) {
  const std::string& j = m.last;
  return "| " + file + " | " + (extra.empty() ? "default" : "`" + extra + "`") + " | " +
         fmt("%.0f", number(j, "vertices")) + " | " + fmt("%.0f", number(j, "edges")) + " | " +
         fmt("%.6g", number(j, "initial_chi2")) + " | " + fmt("%.6f", number(j, "final_chi2")) +
         " | " + fmt("%.0f", number(j, "iterations")) + " | " + fmt("%.3f", m.opt) + " | " +
         fmt("%.3f", m.total) + " |\n";
}

std::string incrementalRow(const std::string& file, const std::string& extra, const Measured& m) {
  const std::string& j = m.last;
  return "| " + file + " | `" + extra + "` | " + fmt("%.3f", m.total) + " | " +
         fmt("%.3f", m.median_ms) + " | " + fmt("%.3f", m.p95) + " | " + fmt("%.1f", m.max) +
         " | " + fmt("%.6f", number(j, "chi2_after_last_update")) + " | " +
         fmt("%.6f", number(j, "chi2_after_final_batch")) + " |\n";
}

// The 1-minute load average (/proc/loadavg), or -1 where there is none: the
// latencies are wall time, so the table says how busy the machine was.
double loadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  if (!(in >> load)) return -1.0;
  return load;
}

// Replaces the section between the markers of `doc` (or appends it), atomically.
void replaceSection(const std::filesystem::path& doc, const std::string& section) {
  const std::string begin = "<!-- posegraph_benchmark:begin -->";
  const std::string end = "<!-- posegraph_benchmark:end -->\n";
  std::string text;
  if (std::ifstream in(doc); in) {
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const auto b = text.find(begin);
  const auto e = text.find(end);
  if (b != std::string::npos && e != std::string::npos) {
    text = text.substr(0, b) + section + text.substr(e + end.size());
  } else {
    text += "\n" + section;
  }
  const auto tmp = doc.string() + ".tmp";
  std::ofstream(tmp) << text;
  std::filesystem::rename(tmp, doc);
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path data = OMNIMAPPER_DATA_DEFAULT;
  if (const char* env = std::getenv("OMNIMAPPER_DATA")) data = env;
  std::filesystem::path doc = std::filesystem::path(OMNIMAPPER_SOURCE_DIR) / "docs/benchmarks.md";
  int runs = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data") data = argv[i + 1];
    else if (a == "--doc") doc = argv[i + 1];
    else if (a == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
  }
  const std::string cli = OMNIMAPPER_CLI;
  const double load_before = loadAverage();
  std::ostringstream batch_table, inc_table;
  batch_table << "| graph | options | \\|V\\| | \\|E\\| | initial χ² | final χ² | iterations | optimise s | total s |\n"
              << "|---|---|---|---|---|---|---|---|---|\n";
  inc_table << "| graph | options | total s | median ms | p95 ms | max ms | χ² after last update | χ² after final batch |\n"
            << "|---|---|---|---|---|---|---|---|\n";
  for (const Case& c : kCases) {
    const auto path = data / "posegraph" / c.file;
    if (!std::filesystem::exists(path)) {
      std::cerr << "skip (missing): " << path << "\n";
      continue;
    }
    for (int mode = 0; mode < 2; ++mode) {
      const std::string& extra = mode == 0 ? c.batch_args : c.incremental_args;
      if (mode == 1 && extra.empty()) continue;
      const std::optional<Measured> m = measure(cli, path, extra, runs);
      if (!m) {
        std::cerr << "FAILED: " << c.file << " " << extra << "\n";
        continue;
      }
      (mode == 0 ? batch_table : inc_table)
          << (mode == 0 ? batchRow(c.file, extra, *m) : incrementalRow(c.file, extra, *m));
      std::cerr << "done: " << c.file << " " << extra << "\n";
    }
  }

  std::ostringstream section;
  section << "<!-- posegraph_benchmark:begin -->\n"
          << "Measured by `build/benchmarks/posegraph_benchmark --runs " << runs
          << "` (median of the runs; whole-process wall time from `omnimapper optimize --json`; "
          << "1-minute load average " << fmt("%.1f", load_before) << " at the start, "
          << fmt("%.1f", loadAverage()) << " at the end).\n\n"
          << "### Batch\n\n" << batch_table.str() << "\n### Incremental (sliding re-linearisation, vertex by vertex)\n\n"
          << inc_table.str() << "<!-- posegraph_benchmark:end -->\n";
  std::cout << section.str();

  replaceSection(doc, section.str());
  std::cerr << "updated " << doc << "\n";
  return 0;
}
