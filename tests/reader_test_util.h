// Helpers for dataset-reader and text-file tests. The compressed writers need
// the test to link ZLIB::ZLIB / BZip2::BZip2 (only when it calls them).
#pragma once

#include <bzlib.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"

namespace omnimapper::testing {

/// Every element next() yields, failing the test on a read error.
inline std::vector<core::Element> drain(core::DatasetReader& r) {
  std::vector<core::Element> out;
  while (true) {
    auto e = r.next();
    EXPECT_TRUE(e.ok()) << e.error();
    if (!e.ok() || !e->has_value()) break;
    out.push_back(**e);
  }
  return out;
}

/// ReaderOptions of ReadMode::kTimeWindow over [start, end] (dataset time, inclusive).
inline core::ReaderOptions timeWindow(core::Timestamp start, core::Timestamp end) {
  core::ReaderOptions o;
  o.mode = core::ReadMode::kTimeWindow;
  o.start = start;
  o.end = end;
  return o;
}

/// Every element `r` yields in the time window [start, end], which it must
/// accept (else a test failure and nothing read).
inline std::vector<core::Element> drainWindow(core::DatasetReader& r, core::Timestamp start,
                                              core::Timestamp end) {
  const core::Status s = r.setOptions(timeWindow(start, end));
  EXPECT_TRUE(s.ok()) << s.message();
  return s.ok() ? drain(r) : std::vector<core::Element>();
}

/// The reader of a successful open(), or null (failing the test, with its error).
template <typename T>
std::unique_ptr<T> valueOrNull(core::Result<std::unique_ptr<T>> r) {
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? std::move(r).value() : nullptr;
}

/// What a reader yields that must open: its stats right after open() and every element.
template <typename Stats>
struct OpenedRead {
  Stats stats{};
  std::vector<core::Element> elements;
};

/// Reader::open(options), which must succeed (else a test failure and nothing
/// read), then drain(): for the checks of a reader's error policies.
template <typename Reader, typename Options>
auto openAndDrain(const Options& options) {
  auto reader = valueOrNull(Reader::open(options));
  OpenedRead<std::decay_t<decltype(reader->stats())>> out;
  if (!reader) return out;
  out.stats = reader->stats();
  out.elements = drain(*reader);
  return out;
}

/// The error of a call that must fail ("" and a test failure when it succeeds).
template <typename T>
std::string errorOf(const core::Result<T>& r) {
  EXPECT_FALSE(r.ok());
  return r.ok() ? std::string() : r.error();
}

/// Reader::open(options): the reader, or null (failing the test, with its error).
template <typename Reader, typename Options>
std::unique_ptr<Reader> openReader(const Options& options) {
  return valueOrNull(Reader::open(options));
}

/// The error of Reader::open(options), which must fail.
template <typename Reader, typename Options>
std::string openReaderError(const Options& options) {
  return errorOf(Reader::open(options));
}

/// Writes `text` to `path` as is (binary).
inline void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// Writes `text` gzip-compressed to `path`.
inline void writeGzip(const std::filesystem::path& path, const std::string& text) {
  gzFile f = gzopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr) << path;
  ASSERT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  ASSERT_EQ(gzclose(f), Z_OK);
}

/// `text` as one bzip2 stream (the bytes of a .bz2 file).
inline std::string bzip2Bytes(const std::string& text) {
  unsigned int size = static_cast<unsigned int>(text.size() + text.size() / 100 + 600);
  std::string out(size, '\0');
  std::string in = text;  // the API takes a non-const source
  const int rc = BZ2_bzBuffToBuffCompress(out.data(), &size, in.data(),
                                          static_cast<unsigned int>(in.size()), 9, 0, 0);
  EXPECT_EQ(rc, BZ_OK);
  out.resize(rc == BZ_OK ? size : 0);
  return out;
}

/// Writes `text` bzip2-compressed to `path`.
inline void writeBzip2(const std::filesystem::path& path, const std::string& text) {
  writeFile(path, bzip2Bytes(text));
}

}  // namespace omnimapper::testing
