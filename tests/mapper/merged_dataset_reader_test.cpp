// MergedDatasetReader: two CSV test datasets read as one stream, by stamp,
// with unique ids, raw data from the owning child (eager and lazy), the
// window applied to the merged stream, per-sensor cursors, and the errors.
#include "omnimapper/core/data/merged_dataset_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "csv_test_reader.h"

namespace omnimapper::core {
namespace {

using ::testing::HasSubstr;

std::string writeCsv(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::unique_ptr<MergedDatasetReader> makeMerged() {
  std::vector<std::unique_ptr<DatasetReader>> children;
  children.push_back(std::make_unique<testing::CsvTestReader>(
      writeCsv("merged_a.csv", "10,imu,a0\n20,imu,a1\n30,imu,a2\n40,imu,a3\n")));
  children.push_back(std::make_unique<testing::CsvTestReader>(
      writeCsv("merged_b.csv", "15,gnss,b0\n30,gnss,b1\n")));
  auto r = MergedDatasetReader::create(std::move(children), {"a", "b"});
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? std::move(r).value() : nullptr;
}

std::string payload(const Element& e) {
  const auto* p = dynamic_cast<const testing::TextPayload*>(e.raw.get());
  return p ? p->text : "";
}

TEST(MergedDatasetReaderTest, MergesByStampWithUniqueIdsAndRawData) {
  auto r = makeMerged();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"imu", "gnss"}));
  ASSERT_TRUE(r->extent().has_value());
  EXPECT_EQ(r->extent()->elements, 6u);
  std::vector<std::string> order;
  std::vector<ElementId> ids;
  while (true) {
    auto e = r->next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!e->has_value()) break;
    order.push_back(payload(**e));
    ids.push_back((*e)->id);
  }
  // Equal stamps (30): the earlier dataset first.
  EXPECT_EQ(order, (std::vector<std::string>{"a0", "b0", "a1", "a2", "b1", "a3"}));
  EXPECT_EQ(ids, (std::vector<ElementId>{0, 1, 2, 3, 4, 5}));
}

TEST(MergedDatasetReaderTest, LazyLoadWindowAndSensorCursor) {
  auto r = makeMerged();
  ASSERT_TRUE(r);
  ReaderOptions o;
  o.mode = ReadMode::kTimeWindow;
  o.start = Timestamp(15);
  o.end = Timestamp(30);
  o.load_raw = false;
  ASSERT_TRUE(r->setOptions(o).ok());
  std::vector<Element> got;
  while (true) {
    auto e = r->next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!e->has_value()) break;
    EXPECT_FALSE((*e)->hasRaw());
    got.push_back(**e);
  }
  ASSERT_EQ(got.size(), 4u);  // b0, a1, a2, b1
  ASSERT_TRUE(r->load(got[3]).ok());
  EXPECT_EQ(payload(got[3]), "b1");
  ASSERT_TRUE(r->load(got[2]).ok());
  EXPECT_EQ(payload(got[2]), "a2");
  auto g = r->next("gnss");
  ASSERT_TRUE(g.ok() && g->has_value());
  EXPECT_EQ((*g)->stamp, Timestamp(15));
}

TEST(MergedDatasetReaderTest, DuplicateSensorsAndNoChildAreErrors) {
  std::vector<std::unique_ptr<DatasetReader>> children;
  children.push_back(
      std::make_unique<testing::CsvTestReader>(writeCsv("merged_c.csv", "10,imu,a\n")));
  children.push_back(
      std::make_unique<testing::CsvTestReader>(writeCsv("merged_d.csv", "12,imu,b\n")));
  auto r = MergedDatasetReader::create(std::move(children), {"datasets[0]", "datasets[1]"});
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("sensor 'imu' is in both datasets[0] and datasets[1]"));
  EXPECT_FALSE(MergedDatasetReader::create({}, {}).ok());
}

}  // namespace
}  // namespace omnimapper::core
