// Tests of omnimapper/core/graph/values.h: insert/overwrite, lookup, erase, keys.
#include "omnimapper/core/graph/values.h"

#include <gtest/gtest.h>

namespace omnimapper::core {
namespace {

TEST(ValuesTest, InsertFindEraseKeys) {
  Values v;
  EXPECT_TRUE(v.empty());
  v.insertPose2(X(2), Pose2(1.0, 2.0, 0.5));
  v.insertPose3(X(1), Pose3());
  v.insert(L(7), Variable::fromPoint3(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(v.size(), 3u);
  EXPECT_TRUE(v.contains(X(2)));
  EXPECT_FALSE(v.contains(X(3)));
  EXPECT_EQ(v.find(X(3)), nullptr);
  ASSERT_NE(v.find(L(7)), nullptr);
  EXPECT_EQ(v.find(L(7))->point3(), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(v.pose2(X(2)).isApprox(Pose2(1.0, 2.0, 0.5), 0.0));
  EXPECT_EQ(v.at(X(1)).type(), VariableType::pose3());
  // Sorted by key: symbol first, then index.
  EXPECT_EQ(v.keys(), (std::vector<Key>{L(7), X(1), X(2)}));
  // Overwrite keeps one entry.
  v.insertPose2(X(2), Pose2(0.0, 0.0, 1.0));
  EXPECT_EQ(v.size(), 3u);
  EXPECT_NEAR(v.pose2(X(2)).theta(), 1.0, 0.0);
  v.at(X(2)).mutableValue()[0] = 5.0;
  EXPECT_EQ(v.pose2(X(2)).x(), 5.0);
  EXPECT_TRUE(v.erase(X(2)));
  EXPECT_FALSE(v.erase(X(2)));
  EXPECT_EQ(v.size(), 2u);
  int n = 0;
  for (const auto& [key, var] : v) {
    (void)var;
    EXPECT_TRUE(key == L(7) || key == X(1));
    ++n;
  }
  EXPECT_EQ(n, 2);
}

}  // namespace
}  // namespace omnimapper::core
