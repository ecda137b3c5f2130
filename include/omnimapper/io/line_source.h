// LineSource: the one way the text formats (trajectories, graphs, CARMEN
// logs, CSV logs, list files) read lines, from a plain, gzip or bzip2 file.
//
// Compression is chosen by the file's first bytes (gzip 1f 8b, bzip2 "BZh"),
// never by its extension, so a renamed file still reads. A UTF-8 byte order
// mark at the start of the (decompressed) text is skipped. Lines end at '\n';
// a '\r' before it is dropped; a last line without '\n' is still a line.
//
// Errors (core::Status, never an exception) name "<name>:<line>: ...": a NUL
// byte (a binary file read as text), a read error, truncated or corrupt
// compressed data. Opening errors name the path: missing, a folder,
// unreadable.
//
// Not thread-safe; one reader per LineSource. Move-only (it owns the file).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::io {

enum class Compression { kNone, kGzip, kBzip2 };

/// "plain", "gzip" or "bzip2".
const char* compressionName(Compression compression);

/// A source of decompressed bytes (plain file, gzip, bzip2 or memory).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Fills up to `size` bytes; 0 at the end of the data. Error on a read or
  /// decompression failure (message without the file name: the caller adds it).
  virtual core::Result<std::size_t> read(char* out, std::size_t size) = 0;
};

class LineSource {
 public:
  /// Opens `path`, detecting the compression from its first bytes.
  static core::Result<LineSource> open(const std::filesystem::path& path);
  /// As open(), but a compressed file is an error: for readers that later
  /// seek to a line's byte offset (lineOffset()) in the file itself.
  static core::Result<LineSource> openPlain(const std::filesystem::path& path);
  /// Lines of `text` (already in memory); `name` is used in errors.
  static LineSource fromText(std::string text, std::string name);

  LineSource(LineSource&&) noexcept;
  LineSource& operator=(LineSource&&) noexcept;
  ~LineSource();

  /// Reads the next line into `*line` (without '\n' / "\r\n"). Returns false
  /// at the end of the data; an error names "<name>:<line>: ".
  core::Result<bool> next(std::string* line);

  /// Calls `fn(line)` (returning core::Status) for every remaining line; the
  /// first error of `fn` is returned as is, a read error with
  /// `error_prefix` in front ("csv_log: ").
  template <typename Fn>
  core::Status forEach(const std::string& error_prefix, Fn&& fn) {
    std::string line;
    while (true) {
      auto more = next(&line);
      if (!more.ok()) return core::Status::Error(error_prefix + more.error());
      if (!*more) return core::Status::Ok();
      if (core::Status s = fn(line); !s.ok()) return s;
    }
  }

  /// 1-based number of the line last returned by next() (0 before the first).
  std::uint64_t lineNumber() const { return line_number_; }
  /// Offset of the last returned line's first byte in the decompressed text
  /// (the BOM counts), for readers that seek back to a line in a plain file.
  std::uint64_t lineOffset() const { return line_offset_; }
  /// The file name (without folders) or the name given to fromText().
  const std::string& name() const { return name_; }
  Compression compression() const { return compression_; }
  /// "<name>:<line>: " for the line last returned.
  std::string where() const;

 private:
  LineSource(std::unique_ptr<ByteSource> bytes, std::string name, Compression compression);
  core::Status refill();

  std::unique_ptr<ByteSource> bytes_;
  std::string name_;
  Compression compression_ = Compression::kNone;
  std::string buffer_;
  std::size_t pos_ = 0;             ///< next unread byte of buffer_
  std::uint64_t buffer_start_ = 0;  ///< offset of buffer_[0] in the text
  bool eof_ = false;
  bool first_ = true;
  std::uint64_t line_number_ = 0;
  std::uint64_t line_offset_ = 0;
};

/// Where a time-stamped record lives in a plain text file, for readers that
/// index a file when opened and seek back to the line later (csv_log, kaist).
struct LineRecord {
  core::Timestamp stamp;
  std::uint64_t offset = 0;  ///< LineSource::lineOffset() of its line
  std::uint64_t line = 0;    ///< 1-based line number
};

/// The whole decompressed content of `path` (plain, gzip or bzip2, by magic
/// bytes). Errors name the file: missing, a directory, unreadable, truncated
/// or corrupt compressed data. Unlike LineSource it keeps NUL bytes and a BOM.
core::Result<std::string> readWholeFile(const std::filesystem::path& path);

}  // namespace omnimapper::io
