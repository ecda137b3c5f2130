// Replays the fuzz corpus that is committed (tests/fuzz/seeds/<target>/ and
// tests/fuzz/regressions/<target>/) through the same entry functions the
// libFuzzer programs call, in the normal g++ build (and under ASan/UBSan in
// the sanitizer job). A regression file is an input that once crashed a
// target; it must now give a clear rejection or a correct read. A seed is a
// small valid dataset of the target's layout: it must be accepted with at
// least one element, which checks that the harness really reaches the reader.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "fuzz_targets.h"

namespace omnimapper::fuzz {

// gtest prints the parameter in test names and failures (found by ADL, so not in the
// anonymous namespace).
void PrintTo(const FuzzTarget& target, std::ostream* os) { *os << target.name; }

namespace {

namespace fs = std::filesystem;

const fs::path kCorpusRoot = fs::path(OMNIMAPPER_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file()) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

FuzzOutcome replay(const FuzzTarget& target, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return target.entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

class FuzzCorpus : public ::testing::TestWithParam<FuzzTarget> {
 protected:
  static void SetUpTestSuite() { spdlog::set_level(spdlog::level::off); }
  static void TearDownTestSuite() { spdlog::set_level(spdlog::level::info); }
};

TEST_P(FuzzCorpus, SeedsAreAccepted) {
  const auto seeds = filesIn(kCorpusRoot / "seeds" / GetParam().name);
  ASSERT_FALSE(seeds.empty()) << "no committed seed for target " << GetParam().name;
  for (const fs::path& seed : seeds) {
    const FuzzOutcome out = replay(GetParam(), seed);
    EXPECT_TRUE(out.ok) << seed << ": " << out.error;
    EXPECT_GT(out.elements, 0u) << seed;
  }
}

TEST_P(FuzzCorpus, RegressionsGiveAnOutcome) {
  for (const fs::path& input : filesIn(kCorpusRoot / "regressions" / GetParam().name)) {
    const FuzzOutcome out = replay(GetParam(), input);
    // Reaching here means no crash; a rejection must say why.
    if (!out.ok) {
      EXPECT_FALSE(out.error.empty()) << input;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpus, ::testing::ValuesIn(fuzzTargets()),
                         [](const ::testing::TestParamInfo<FuzzTarget>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace omnimapper::fuzz
