// core::StreamIndex and the DatasetReader cursors over it, on a fake reader
// with three sensors: merge order (stamp, then sensor, then record), element
// ids, per-sensor cursors independent of next(), the time window (binary
// search and the base's skipping), extent(), and an explicit entry order.
#include <gtest/gtest.h>

#include "omnimapper/core/data/dataset_reader.h"
#include "reader_test_util.h"

namespace omnimapper::core {
namespace {

Timestamp ms(std::int64_t v) { return Timestamp(v * 1000000); }

// Sensors a, b, c with the stamps below; location.index carries the record.
class FakeReader : public DatasetReader {
 public:
  FakeReader() = default;  // without an index (and without readNext of its own)
  explicit FakeReader(StreamIndex index) { setStreamIndex(std::move(index)); }
  std::vector<std::string> sensors() const override { return streamIndex().sensors(); }

 protected:
  Element indexedElement(const StreamIndex::Entry& entry) const override {
    Element e;
    e.location.index = entry.record;
    e.location.path = "fake/" + std::to_string(entry.sensor);
    return e;
  }
  Result<std::shared_ptr<const RawData>> loadRaw(const Element&) override {
    return std::shared_ptr<const RawData>();  // no payload: elements stay without raw data
  }
};

StreamIndex threeSensors() {
  return StreamIndex::merge({"a", "b", "c"}, {{ms(10), ms(20), ms(30)},   // a
                                              {ms(20), ms(25)},           // b
                                              {ms(5), ms(20), ms(40)}});  // c
}

std::string order(const std::vector<Element>& elements) {
  std::string out;
  for (const Element& e : elements) {
    out += e.sensor + std::to_string(e.location.index) + "@" +
           std::to_string(e.stamp.nanoseconds() / 1000000) + " ";
  }
  return out;
}

TEST(StreamIndexTest, MergesByStampThenSensorThenRecord) {
  FakeReader r(threeSensors());
  const auto all = omnimapper::testing::drain(r);
  EXPECT_EQ(order(all), "c0@5 a0@10 a1@20 b0@20 c1@20 b1@25 a2@30 c2@40 ");
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].id, i);
  EXPECT_EQ(all[3].location.path, "fake/1");
  const auto extent = r.extent();
  ASSERT_TRUE(extent);
  EXPECT_EQ(extent->elements, 8u);
  EXPECT_EQ(extent->span.start, ms(5));
  EXPECT_EQ(extent->span.end, ms(40));
}

TEST(StreamIndexTest, PerSensorCursorsKeepTheMergedIdsAndDoNotMoveNext) {
  FakeReader r(threeSensors());
  auto first = r.next();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((**first).sensor, "c");
  std::vector<ElementId> b_ids;
  while (true) {
    auto e = r.next("b");
    ASSERT_TRUE(e.ok()) << e.error();
    if (!e->has_value()) break;
    b_ids.push_back((**e).id);
  }
  EXPECT_EQ(b_ids, (std::vector<ElementId>{3, 5}));
  auto c0 = r.next("c");
  ASSERT_TRUE(c0.ok() && c0->has_value());
  EXPECT_EQ((**c0).id, 0u);  // c's own cursor starts at its first record
  auto second = r.next();
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((**second).id, 1u);  // next() went on where it was
  EXPECT_FALSE(r.next("nope").ok());
}

TEST(StreamIndexTest, TimeWindowAppliesToBothCursors) {
  FakeReader r(threeSensors());
  EXPECT_EQ(order(omnimapper::testing::drainWindow(r, ms(20), ms(30))),
            "a1@20 b0@20 c1@20 b1@25 a2@30 ");
  std::vector<std::string> c;
  while (true) {
    auto e = r.next("c");
    ASSERT_TRUE(e.ok());
    if (!e->has_value()) break;
    c.push_back(order({**e}));
  }
  EXPECT_EQ(c, std::vector<std::string>{"c1@20 "});
  EXPECT_EQ(r.extent()->elements, 8u);  // the extent is the whole dataset's
}

TEST(StreamIndexTest, ExplicitOrderIsKeptAndWindowedWithoutBinarySearch) {
  // A reader's own order (e.g. an event file) need not be sorted by stamp;
  // the base then skips what lies outside the window instead of seeking.
  std::vector<StreamIndex::Entry> entries = {
      {ms(1), 0, 0}, {ms(3), 1, 0}, {ms(2), 0, 1}, {ms(4), 1, 1}};
  StreamIndex index({"x", "y"}, entries);
  EXPECT_FALSE(index.timeOrdered());
  EXPECT_EQ(index.positionsOf(1), (std::vector<std::size_t>{1, 3}));
  FakeReader all(index);
  EXPECT_EQ(order(omnimapper::testing::drain(all)), "x0@1 y0@3 x1@2 y1@4 ");
  FakeReader windowed(index);
  // Stream order: 1 is skipped, 3 is in, 2 is in, 4 ends the window.
  EXPECT_EQ(order(omnimapper::testing::drainWindow(windowed, ms(2), ms(3))), "y0@3 x1@2 ");
}

TEST(StreamIndexTest, EmptyIndexEndsAtOnceAndNoIndexIsAnError) {
  FakeReader empty{StreamIndex()};
  EXPECT_EQ(empty.extent()->elements, 0u);
  auto e = empty.next();
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e->has_value());
  FakeReader none;
  EXPECT_FALSE(none.extent().has_value());
  EXPECT_FALSE(none.next().ok());
}

}  // namespace
}  // namespace omnimapper::core
