// io::LineSource and io::readWholeFile: plain, gzip and bzip2 files chosen by
// their bytes (not their names), line numbers, CRLF, a UTF-8 BOM, NUL bytes,
// truncated data and missing files. Fixtures are written here.
#include "omnimapper/io/line_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::io {
namespace {

using omnimapper::testing::errorOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kText = "# header\r\nfirst line\n\nthird line\nlast without newline";
const std::vector<std::string> kLines = {"# header", "first line", "", "third line",
                                         "last without newline"};

std::vector<std::string> readAll(LineSource& src) {
  std::vector<std::string> out;
  std::string line;
  while (true) {
    auto more = src.next(&line);
    EXPECT_TRUE(more.ok()) << more.error();
    if (!more.ok() || !*more) break;
    EXPECT_EQ(src.lineNumber(), out.size() + 1);
    out.push_back(line);
  }
  return out;
}

TEST(LineSourceTest, ReadsPlainGzipAndBzip2ByContent) {
  const fs::path dir = testing::scratchDir("line_source_formats");
  // Misleading names on purpose: the bytes decide.
  omnimapper::testing::writeFile(dir / "plain.gz", kText);
  omnimapper::testing::writeGzip(dir / "gzip.txt", kText);
  omnimapper::testing::writeBzip2(dir / "bzip2.log", kText);
  const std::pair<const char*, Compression> cases[] = {{"plain.gz", Compression::kNone},
                                                       {"gzip.txt", Compression::kGzip},
                                                       {"bzip2.log", Compression::kBzip2}};
  for (const auto& [name, compression] : cases) {
    auto src = LineSource::open(dir / name);
    ASSERT_TRUE(src.ok()) << src.error();
    EXPECT_EQ(src->compression(), compression) << name;
    EXPECT_EQ(src->name(), name);
    EXPECT_EQ(readAll(*src), kLines) << name;
    auto whole = readWholeFile(dir / name);
    ASSERT_TRUE(whole.ok()) << whole.error();
    EXPECT_EQ(*whole, kText) << name;
  }
}

TEST(LineSourceTest, LongLinesAndConcatenatedBzip2Streams) {
  const fs::path dir = testing::scratchDir("line_source_long");
  // Lines longer than the 64 KiB read chunk, and two bzip2 streams in one
  // file (as pbzip2 writes): every line comes back, numbered across both.
  const std::string long_line(200000, 'x');
  const std::string a = long_line + "\nshort\n";
  const std::string b = "second stream\n" + long_line + "y\n";
  omnimapper::testing::writeFile(
      dir / "two.bz2", omnimapper::testing::bzip2Bytes(a) + omnimapper::testing::bzip2Bytes(b));
  auto src = LineSource::open(dir / "two.bz2");
  ASSERT_TRUE(src.ok()) << src.error();
  const std::vector<std::string> expected = {long_line, "short", "second stream", long_line + "y"};
  EXPECT_EQ(readAll(*src), expected);
  EXPECT_EQ(*readWholeFile(dir / "two.bz2"), a + b);
}

TEST(LineSourceTest, SkipsAUtf8ByteOrderMarkOnTheFirstLineOnly) {
  auto src = LineSource::fromText("\xEF\xBB\xBFt,x\n\xEF\xBB\xBFkept\n", "bom.csv");
  std::string line;
  ASSERT_TRUE(*src.next(&line));
  EXPECT_EQ(line, "t,x");
  EXPECT_EQ(src.lineOffset(), 0u);
  ASSERT_TRUE(*src.next(&line));
  EXPECT_EQ(line, "\xEF\xBB\xBFkept");  // not at the start of the text: data
  EXPECT_EQ(src.lineOffset(), 7u);
  EXPECT_FALSE(*src.next(&line));
}

TEST(LineSourceTest, ANulByteIsAnErrorNamingFileAndLine) {
  const fs::path dir = testing::scratchDir("line_source_nul");
  omnimapper::testing::writeBzip2(dir / "binary.clf.bz2", std::string("ok\nbad\0byte\n", 12));
  auto src = LineSource::open(dir / "binary.clf.bz2");
  ASSERT_TRUE(src.ok()) << src.error();
  std::string line;
  ASSERT_TRUE(*src->next(&line));
  EXPECT_THAT(errorOf(src->next(&line)), HasSubstr("binary.clf.bz2:2: NUL byte at column 4"));
}

TEST(LineSourceTest, TruncatedCompressedDataIsAnError) {
  const fs::path dir = testing::scratchDir("line_source_truncated");
  std::string text;
  for (int i = 0; i < 5000; ++i) text += "line " + std::to_string(i * 7919) + "\n";
  omnimapper::testing::writeGzip(dir / "full.gz", text);
  const std::string gz = *readWholeFile(dir / "full.gz");  // decompressed: check the writer
  ASSERT_EQ(gz, text);
  std::ifstream in(dir / "full.gz", std::ios::binary);
  const std::string gz_bytes((std::istreambuf_iterator<char>(in)), {});
  omnimapper::testing::writeFile(dir / "cut.gz", gz_bytes.substr(0, gz_bytes.size() / 2));
  const std::string bz = omnimapper::testing::bzip2Bytes(text);
  omnimapper::testing::writeFile(dir / "cut.bz2", bz.substr(0, bz.size() / 2));
  for (const char* name : {"cut.gz", "cut.bz2"}) {
    auto src = LineSource::open(dir / name);
    ASSERT_TRUE(src.ok()) << src.error();
    std::string line, error;
    while (true) {
      auto more = src->next(&line);
      if (!more.ok()) {
        error = more.error();
        break;
      }
      if (!*more) break;
    }
    EXPECT_THAT(error, HasSubstr(std::string(name) + ":")) << name;
    EXPECT_THAT(error, HasSubstr("truncated")) << name;
    EXPECT_THAT(readWholeFile(dir / name).error(), HasSubstr("truncated")) << name;
  }
}

TEST(LineSourceTest, OpeningErrorsNameThePath) {
  const fs::path dir = testing::scratchDir("line_source_missing");
  EXPECT_THAT(errorOf(LineSource::open(dir / "nope.txt")), HasSubstr("nope.txt': no such file"));
  EXPECT_THAT(errorOf(LineSource::open(dir)), HasSubstr("it is a directory"));
  omnimapper::testing::writeFile(dir / "empty.txt", "");
  auto empty = LineSource::open(dir / "empty.txt");
  ASSERT_TRUE(empty.ok());
  std::string line;
  EXPECT_FALSE(*empty->next(&line));
}

}  // namespace
}  // namespace omnimapper::io
