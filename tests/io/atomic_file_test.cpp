// Unit tests of io::writeFileAtomic: content, replacement, no temporary left behind, and
// errors that name the path and the system reason.
#include "omnimapper/io/atomic_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "omnimapper/io/trajectory_file.h"
#include "test_data.h"
#include "text_file_util.h"

namespace omnimapper::io {
namespace {

using omnimapper::testing::slurp;

std::size_t entries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) {
    ++n;
  }
  return n;
}

TEST(AtomicFile, WritesAndReplaces) {
  const auto dir = testing::scratchDir("atomic_write");
  const auto path = dir / "out.txt";
  std::string big(1 << 20, 'a');
  big.append("\nend\0with nul", 13);
  ASSERT_TRUE(writeFileAtomic(path, big).ok());
  EXPECT_EQ(slurp(path), big);
  ASSERT_TRUE(writeFileAtomic(path, "second").ok());
  EXPECT_EQ(slurp(path), "second");
  ASSERT_TRUE(writeFileAtomic(path, "").ok());
  EXPECT_EQ(slurp(path), "");
  EXPECT_EQ(entries(dir), 1u);  // no temporary left behind
}

// writeTum streams through writeFileAtomicStreamed in 1 MB pieces (a long
// run's trajectory never exists as one string); the file is byte-identical
// to formatTum's, across several pieces.
TEST(AtomicFile, StreamedTrajectoryEqualsTheWholeString) {
  core::Trajectory traj;
  for (int k = 0; k < 50000; ++k) {
    const double s = 0.01 * k;
    ASSERT_TRUE(traj.append(core::Timestamp::fromSeconds(1e9 + s),
                            core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ())),
                                        Eigen::Vector3d(std::cos(s), std::sin(s), 0.001 * s)))
                    .ok());
  }
  const auto dir = testing::scratchDir("atomic_streamed");
  ASSERT_TRUE(writeTum(dir / "traj.tum", traj).ok());
  const std::string whole = formatTum(traj);
  ASSERT_GT(whole.size(), 3u << 20);
  EXPECT_EQ(slurp(dir / "traj.tum"), whole);
  std::size_t pieces = 0;
  ASSERT_TRUE(writeFileAtomicStreamed(dir / "pieces.txt", [&](const AtomicFileSink& sink) {
                for (const char* p : {"a", "", "bc", "\n"}) {
                  sink(p);
                  ++pieces;
                }
              }).ok());
  EXPECT_EQ(pieces, 4u);
  EXPECT_EQ(slurp(dir / "pieces.txt"), "abc\n");
  EXPECT_EQ(entries(dir), 2u);  // no temporary left behind
}

TEST(AtomicFile, MissingFolderNamesPathAndReason) {
  const auto dir = testing::scratchDir("atomic_missing");
  const auto path = dir / "nope" / "out.txt";
  const core::Status s = writeFileAtomic(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'" + path.string() + "'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("No such file or directory"), std::string::npos) << s.message();
}

TEST(AtomicFile, TargetIsADirectoryRemovesTheTemporary) {
  const auto dir = testing::scratchDir("atomic_dir");
  const auto target = dir / "sub";
  std::filesystem::create_directories(target / "child");
  const core::Status s = writeFileAtomic(target, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(target.string()), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("rename"), std::string::npos) << s.message();
  EXPECT_EQ(entries(dir), 1u);  // only "sub": the temporary was removed
  EXPECT_TRUE(std::filesystem::is_directory(target));
}

}  // namespace
}  // namespace omnimapper::io
