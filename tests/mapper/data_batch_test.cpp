// DataBatch: ordering, id uniqueness, O(1) operations, raw-data release.
#include "omnimapper/core/data/data_batch.h"

#include <gtest/gtest.h>

#include <chrono>

namespace omnimapper::core {
namespace {

struct Blob : RawData {
  explicit Blob(std::size_t n) : bytes(n, 'x') {}
  std::size_t byteSize() const override { return sizeof(*this) + bytes.capacity(); }
  std::string bytes;
};

Element element(ElementId id, std::size_t raw_bytes = 0) {
  Element e;
  e.id = id;
  e.stamp = Timestamp(static_cast<std::int64_t>(id) * 1000);
  e.sensor = "s";
  if (raw_bytes > 0) e.raw = std::make_shared<Blob>(raw_bytes);
  return e;
}

TEST(DataBatchTest, KeepsPushOrderAtBothEnds) {
  DataBatch b;
  EXPECT_TRUE(b.empty());
  EXPECT_FALSE(b.popFront().has_value());
  EXPECT_FALSE(b.popBack().has_value());
  EXPECT_TRUE(b.pushBack(element(2)));
  EXPECT_TRUE(b.pushBack(element(3)));
  EXPECT_TRUE(b.pushFront(element(1)));
  EXPECT_TRUE(b.pushBack(element(4)));
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b.front().id, 1u);
  EXPECT_EQ(b.back().id, 4u);
  std::vector<ElementId> order;
  for (const Element& e : b) order.push_back(e.id);
  EXPECT_EQ(order, (std::vector<ElementId>{1, 2, 3, 4}));
  EXPECT_EQ(b.popFront()->id, 1u);
  EXPECT_EQ(b.popBack()->id, 4u);
  EXPECT_FALSE(b.contains(1));
  EXPECT_TRUE(b.contains(2));
  // A retried element pushed back to the front comes out first.
  auto e = b.popFront();
  EXPECT_TRUE(b.pushFront(*e));
  EXPECT_EQ(b.popFront()->id, 2u);
  EXPECT_EQ(b.popFront()->id, 3u);
  EXPECT_TRUE(b.empty());
}

TEST(DataBatchTest, RefusesDuplicateIds) {
  DataBatch b;
  EXPECT_TRUE(b.pushBack(element(5)));
  EXPECT_FALSE(b.pushBack(element(5)));
  EXPECT_FALSE(b.pushFront(element(5)));
  EXPECT_EQ(b.size(), 1u);
  b.popFront();
  EXPECT_TRUE(b.pushFront(element(5)));  // gone, so allowed again
  b.clear();
  EXPECT_FALSE(b.contains(5));
}

// O(1) check without timing thresholds: 3 million mixed operations on a
// batch holding up to a million elements. Any O(n) push, pop or membership
// test would need ~1e12 steps and hit the ctest timeout; the O(1) batch
// takes well under a second. The work is also checked for correctness; the
// generous wall-clock backstop only turns a hang into a clear failure.
TEST(DataBatchTest, OperationsAreConstantTime) {
  constexpr ElementId kN = 1'000'000;
  const auto start = std::chrono::steady_clock::now();
  DataBatch b;
  for (ElementId i = 0; i < kN; ++i) {
    ASSERT_TRUE(i % 2 == 0 ? b.pushBack(element(i)) : b.pushFront(element(i)));
  }
  std::size_t hits = 0;
  for (ElementId i = 0; i < kN; ++i) hits += b.contains(i * 2) ? 1 : 0;  // half are present
  EXPECT_EQ(hits, kN / 2);
  EXPECT_EQ(b.front().id, kN - 1);
  EXPECT_EQ(b.back().id, kN - 2);
  std::size_t popped = 0;
  while (!b.empty()) {
    auto e = popped % 2 == 0 ? b.popFront() : b.popBack();
    ASSERT_TRUE(e.has_value());
    ASSERT_FALSE(b.contains(e->id));
    ++popped;
  }
  EXPECT_EQ(popped, kN);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60));
}

TEST(DataBatchTest, ReleaseRawDropsDataAndUpdatesBudget) {
  MemoryBudget budget(10'000);
  DataBatch b;
  for (ElementId i = 0; i < 4; ++i) {
    Element e = element(i, 1000);
    ASSERT_TRUE(budget.charge(e).ok());
    b.pushBack(e);
  }
  const std::size_t used = budget.used();
  EXPECT_GE(used, 4000u);
  // Release elements 0 and 2 ("their factors exist").
  const std::size_t n = b.releaseRaw([](const Element& e) { return e.id % 2 == 0; }, &budget);
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(budget.used(), used / 2);
  std::vector<bool> has;
  for (const Element& e : b) has.push_back(e.hasRaw());
  EXPECT_EQ(has, (std::vector<bool>{false, true, false, true}));
  EXPECT_EQ(b.releaseRaw([](const Element&) { return true; }, &budget), 2u);
  EXPECT_EQ(budget.used(), 0u);
}

}  // namespace
}  // namespace omnimapper::core
