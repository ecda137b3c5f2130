// DatasetReader base behaviour on a CSV-backed test reader: stream and
// time-window modes, per-sensor cursors, lazy loading from the element's
// location, and the memory budget.
#include "omnimapper/core/data/dataset_reader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "csv_test_reader.h"
#include "omnimapper/core/data/data_batch.h"
#include "omnimapper/core/data/memory_budget.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::core {
namespace {

using testing::CsvTestReader;
using testing::TextPayload;

// 10 elements, 1 s apart, alternating sensors; payloads of 100 bytes.
std::string writeFixture(const std::string& name) {
  const auto dir = omnimapper::testing::scratchDir(name);
  const std::string path = (dir / "data.csv").string();
  std::ofstream out(path);
  for (int i = 0; i < 10; ++i) {
    out << static_cast<std::int64_t>(i) * 1'000'000'000 << ',' << (i % 2 == 0 ? "imu" : "gps")
        << ',' << std::string(100, static_cast<char>('a' + i)) << '\n';
  }
  return path;
}

using omnimapper::testing::drain;

std::string payload(const Element& e) { return e.rawAs<TextPayload>()->text; }

TEST(DatasetReaderTest, StreamModeDeliversEverythingInOrder) {
  CsvTestReader reader(writeFixture("reader_stream"));
  EXPECT_EQ(reader.sensors(), (std::vector<std::string>{"gps", "imu"}));
  const auto all = drain(reader);
  ASSERT_EQ(all.size(), 10u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, i);
    EXPECT_EQ(all[i].stamp, Timestamp::fromSeconds(static_cast<double>(i)));
    EXPECT_EQ(all[i].location.line, i + 1);
    ASSERT_TRUE(all[i].hasRaw());
    EXPECT_EQ(payload(all[i]), std::string(100, static_cast<char>('a' + i)));
  }
  auto end = reader.next();  // stays at the end
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST(DatasetReaderTest, TimeWindowModeIsInclusiveAndStops) {
  CsvTestReader reader(writeFixture("reader_window"));
  ReaderOptions o =
      omnimapper::testing::timeWindow(Timestamp::fromSeconds(3.0), Timestamp::fromSeconds(6.0));
  const auto w = omnimapper::testing::drainWindow(reader, o.start, o.end);
  ASSERT_EQ(w.size(), 4u);  // 3, 4, 5, 6
  EXPECT_EQ(w.front().stamp, o.start);
  EXPECT_EQ(w.back().stamp, o.end);

  // Per-sensor cursor in the same window, independent of next().
  CsvTestReader r2(writeFixture("reader_window2"));
  ASSERT_TRUE(r2.setOptions(o).ok());
  auto g1 = r2.next("gps");
  ASSERT_TRUE(g1.ok() && g1->has_value());
  EXPECT_EQ((*g1)->stamp, Timestamp::fromSeconds(3.0));
  auto first_any = r2.next();
  EXPECT_EQ((*first_any)->stamp, Timestamp::fromSeconds(3.0));  // next() did not move
  auto g2 = r2.next("gps");
  EXPECT_EQ((*g2)->stamp, Timestamp::fromSeconds(5.0));
  auto g3 = r2.next("gps");
  ASSERT_TRUE(g3.ok());
  EXPECT_FALSE(g3->has_value());  // 7 is past the window
  auto imu = r2.next("imu");
  EXPECT_EQ((*imu)->stamp, Timestamp::fromSeconds(4.0));

  auto bad = r2.next("camera");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("gps imu"), std::string::npos);

  o.end = Timestamp::fromSeconds(1.0);  // end before start
  EXPECT_FALSE(reader.setOptions(o).ok());
  EXPECT_EQ(parseReadMode("time_window").value(), ReadMode::kTimeWindow);
  EXPECT_FALSE(parseReadMode("window").ok());
}

TEST(DatasetReaderTest, LazyModeLoadsFromTheLocation) {
  const std::string path = writeFixture("reader_lazy");
  CsvTestReader reader(path);
  ReaderOptions o;
  o.load_raw = false;
  ASSERT_TRUE(reader.setOptions(o).ok());
  auto all = drain(reader);
  ASSERT_EQ(all.size(), 10u);
  for (const Element& e : all) EXPECT_FALSE(e.hasRaw());
  EXPECT_EQ(reader.loads(), 0u);

  Element& e7 = all[7];
  ASSERT_TRUE(reader.load(e7).ok());
  EXPECT_EQ(reader.loads(), 1u);
  EXPECT_EQ(payload(e7), std::string(100, 'h'));
  ASSERT_TRUE(reader.load(e7).ok());  // already loaded: no re-read
  EXPECT_EQ(reader.loads(), 1u);
  e7.release();
  EXPECT_FALSE(e7.hasRaw());
  ASSERT_TRUE(reader.load(e7).ok());  // released, then reloaded on demand
  EXPECT_EQ(reader.loads(), 2u);
  EXPECT_EQ(payload(e7), std::string(100, 'h'));

  Element broken = all[3];
  broken.location.byte_offset = all[4].location.byte_offset;  // points at another record
  Status s = reader.load(broken);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), std::string::npos);
}

TEST(MemoryBudgetTest, ChargesReleasesAndRefusesWithNumbers) {
  const std::size_t one = TextPayload(std::string(100, 'x')).byteSize();
  MemoryBudget budget(3 * one);
  auto mk = [](ElementId id) {
    Element e;
    e.id = id;
    e.sensor = "imu";
    e.raw = std::make_shared<TextPayload>(std::string(100, 'x'));
    return e;
  };
  Element a = mk(1), b = mk(2), c = mk(3), d = mk(4);
  EXPECT_TRUE(budget.charge(a).ok());
  EXPECT_TRUE(budget.charge(a).ok());  // same element: charged once
  EXPECT_TRUE(budget.charge(b).ok());
  EXPECT_TRUE(budget.charge(c).ok());
  EXPECT_EQ(budget.used(), 3 * one);
  Status s = budget.charge(d);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("memory budget exceeded"), std::string::npos);
  EXPECT_NE(s.message().find(std::to_string(3 * one)), std::string::npos);
  EXPECT_EQ(budget.refusals(), 1u);
  EXPECT_EQ(budget.used(), 3 * one);  // never exceeded
  budget.release(b);
  EXPECT_FALSE(b.hasRaw());
  EXPECT_TRUE(budget.charge(d).ok());
  budget.release(b);  // twice: harmless
  EXPECT_EQ(budget.used(), 3 * one);
  EXPECT_EQ(budget.peak(), 3 * one);
  Element empty;
  EXPECT_TRUE(budget.charge(empty).ok());  // nothing loaded, nothing charged
}

TEST(MemoryBudgetTest, ReaderStaysWithinBudgetAndRecoversAfterRelease) {
  CsvTestReader reader(writeFixture("reader_budget"));
  const std::size_t one = TextPayload(std::string(100, 'x')).byteSize();
  auto budget = std::make_shared<MemoryBudget>(4 * one);
  reader.setMemoryBudget(budget);
  DataBatch batch;
  std::size_t without_raw = 0;
  while (true) {
    auto e = reader.next();
    ASSERT_TRUE(e.ok());
    if (!e->has_value()) break;
    without_raw += (*e)->hasRaw() ? 0 : 1;
    ASSERT_LE(budget->used(), budget->limit());  // never exceeded, at any point
    batch.pushBack(std::move(**e));
  }
  EXPECT_EQ(batch.size(), 10u);
  EXPECT_EQ(without_raw, 6u);  // eager mode degraded to lazy for the excess
  EXPECT_EQ(budget->refusals(), 6u);
  EXPECT_EQ(budget->peak(), 4 * one);

  // Loading another one now is refused with an error, not done silently.
  Element last = batch.back();
  Status s = reader.load(last);
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(last.hasRaw());

  // "Factors exist" for the first two: release them, then the load succeeds.
  batch.releaseRaw([](const Element& e) { return e.id < 2; }, budget.get());
  EXPECT_EQ(budget->used(), 2 * one);
  ASSERT_TRUE(reader.load(last).ok());
  EXPECT_EQ(payload(last), std::string(100, 'j'));
  EXPECT_EQ(budget->used(), 3 * one);
}

}  // namespace
}  // namespace omnimapper::core
