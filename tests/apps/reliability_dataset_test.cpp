// Issue 14, case 1 exactly as reported: the first 1500 lines of the Intel
// corrected log with field 186 of line 722 (FLASER odom_x) set to an outlier,
// mapped with configs/laser_2d.yaml. It used to abort with std::bad_alloc
// (1e4), eat 9 GB (3000) or fail without a line (1e308). Now the config's
// error_policy (reorder) drops the line and counts it, the run finishes, and
// its peak memory (the summary's VmHWM) stays far below 1 GB; under
// error_policy fail it is an error naming the line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "cli_test_util.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::runOmnimapper;
using testing::slurp;

// The first `n` lines of a gzip log (through gzip -dc, which the test machine has).
std::vector<std::string> headOfGzip(const fs::path& gz, std::size_t n) {
  std::vector<std::string> lines;
  FILE* pipe = ::popen(("gzip -dc '" + gz.string() + "'").c_str(), "r");
  if (pipe == nullptr) return lines;
  char buf[65536];
  while (lines.size() < n && std::fgets(buf, sizeof(buf), pipe) != nullptr) {
    std::string l(buf);
    while (!l.empty() && (l.back() == '\n' || l.back() == '\r')) l.pop_back();
    lines.push_back(l);
  }
  ::pclose(pipe);
  return lines;
}

// Peak memory in the run summary ("peak memory:        123.4 MiB (VmHWM)"), MiB.
double peakMib(const std::string& summary) {
  const std::size_t at = summary.find("peak memory:");
  if (at == std::string::npos) return -1.0;
  double v = 0.0;
  char unit[8] = {0};
  if (std::sscanf(summary.c_str() + at + 12, " %lf %7s", &v, unit) != 2) return -1.0;
  const std::string u = unit;
  return u == "GiB" ? v * 1024.0 : u == "MiB" ? v : u == "kB" ? v / 1024.0 : v;
}

TEST(Reliability, IntelLogOdomOutlierDoesNotExplodeMemory) {
  const fs::path intel = testing::dataPath("laser2d/radish_corrected/intel-corrected.log.gz");
  if (!fs::exists(intel)) GTEST_SKIP() << intel << " not found (OMNIMAPPER_DATA)";
  const fs::path dir = testing::scratchDir("rel_intel_outlier");
  const std::vector<std::string> head = headOfGzip(intel, 1500);
  ASSERT_EQ(head.size(), 1500u);
  const fs::path config = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "laser_2d.yaml";
  for (const std::string value : {"1e4", "3000", "1000", "1e308"}) {
    SCOPED_TRACE(value);
    std::vector<std::string> lines = head;
    std::istringstream in(lines[721]);
    std::vector<std::string> f;
    for (std::string t; in >> t;) f.push_back(t);
    ASSERT_EQ(f[0], "FLASER");
    f[185] = value;  // field 186, 1-based: odom_x
    std::string joined;
    for (const std::string& t : f) joined += (joined.empty() ? "" : " ") + t;
    lines[721] = joined;
    const fs::path log = dir / "intel-outlier.log";
    {
      std::ofstream out(log);
      for (const std::string& l : lines) out << l << "\n";
    }
    const fs::path out = dir / ("map_" + value);
    const int rc = runOmnimapper(
        {"run", config.string(), "--dataset", log.string(), "--output", out.string(), "-q"},
        dir / "run.txt");
    const std::string text = slurp(dir / "run.txt");
    ASSERT_EQ(rc, 0) << text;
    EXPECT_THAT(text, HasSubstr("1 odometry jump (dataset.error_policy)"));
    EXPECT_TRUE(fs::exists(out / "map.pgm"));
    const double mib = peakMib(text);
    EXPECT_GT(mib, 0.0) << text;
    EXPECT_LT(mib, 1024.0) << text;
  }
}

}  // namespace
}  // namespace omnimapper
