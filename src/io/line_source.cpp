#include "omnimapper/io/line_source.h"

#include <bzlib.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "omnimapper/core/base/enum_names.h"

namespace omnimapper::io {

using core::Result;
using core::Status;

namespace {

constexpr std::size_t kChunk = 1 << 16;

std::string systemError(const char* fallback) {
  return errno != 0 ? std::strerror(errno) : fallback;
}

class FileHandle {
 public:
  explicit FileHandle(std::FILE* f) : f_(f) {}
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;
  ~FileHandle() {
    if (f_ != nullptr) std::fclose(f_);
  }
  std::FILE* get() const { return f_; }

 private:
  std::FILE* f_;
};

class PlainSource : public ByteSource {
 public:
  explicit PlainSource(std::FILE* f) : file_(f) {}
  Result<std::size_t> read(char* out, std::size_t size) override {
    errno = 0;
    const std::size_t n = std::fread(out, 1, size, file_.get());
    if (n == 0 && std::ferror(file_.get())) return Status::Error(systemError("read error"));
    return n;
  }

 private:
  FileHandle file_;
};

class GzipSource : public ByteSource {
 public:
  explicit GzipSource(gzFile f) : file_(f) { gzbuffer(file_, 1 << 17); }
  ~GzipSource() override {
    if (file_ != nullptr) gzclose(file_);
  }
  Result<std::size_t> read(char* out, std::size_t size) override {
    if (file_ == nullptr) return std::size_t{0};
    const int n = gzread(file_, out, static_cast<unsigned>(size));
    if (n < 0) {
      int err = 0;
      const std::string message = gzerror(file_, &err);
      // zlib says "unexpected end of file" for a cut stream; name it as gzclose would.
      if (err == Z_BUF_ERROR) return Status::Error("truncated gzip data");
      return Status::Error(message);
    }
    if (n > 0) return static_cast<std::size_t>(n);
    // gzclose is where zlib reports a stream that ended early.
    const int rc = gzclose(file_);
    file_ = nullptr;
    if (rc == Z_BUF_ERROR) return Status::Error("truncated gzip data");
    if (rc != Z_OK) return Status::Error("zlib error");
    return std::size_t{0};
  }

 private:
  gzFile file_;
};

// bzip2 through libbz2's stdio interface. A file may hold several streams
// back to back (pbzip2, `cat a.bz2 b.bz2`); each stream end reopens the
// decoder on the bytes it read past that end.
class Bzip2Source : public ByteSource {
 public:
  explicit Bzip2Source(std::FILE* f) : file_(f) {}
  ~Bzip2Source() override { closeStream(); }

  Result<std::size_t> read(char* out, std::size_t size) override {
    while (!done_) {
      if (bz_ == nullptr) {
        if (Status s = openStream(); !s) return s;
        if (done_) break;
      }
      int err = BZ_OK;
      const int n = BZ2_bzRead(&err, bz_, out, static_cast<int>(size));
      if (err == BZ_OK) return static_cast<std::size_t>(n);
      if (err == BZ_STREAM_END) {
        if (Status s = nextStream(); !s) return s;
        if (n > 0) return static_cast<std::size_t>(n);
        continue;
      }
      return Status::Error(errorText(err));
    }
    return std::size_t{0};
  }

 private:
  static std::string errorText(int err) {
    switch (err) {
      case BZ_UNEXPECTED_EOF:
        return "truncated bzip2 data";
      case BZ_DATA_ERROR:
      case BZ_DATA_ERROR_MAGIC:
        return "corrupt bzip2 data";
      case BZ_MEM_ERROR:
        return "out of memory decompressing bzip2 data";
      case BZ_IO_ERROR:
        return systemError("read error");
      default:
        return "bzip2 error " + std::to_string(err);
    }
  }

  Status openStream() {
    // Nothing left after a stream end: the file is done. Anything else must
    // be another stream (BZ2_bzRead then reports bad magic as corrupt data).
    if (started_ && unused_.empty()) {
      const int c = std::fgetc(file_.get());
      if (c == EOF) {
        done_ = true;
        return Status::Ok();
      }
      std::ungetc(c, file_.get());
    }
    started_ = true;
    int err = BZ_OK;
    bz_ = BZ2_bzReadOpen(&err, file_.get(), 0, 0, unused_.empty() ? nullptr : unused_.data(),
                         static_cast<int>(unused_.size()));
    if (err != BZ_OK) {
      closeStream();
      return Status::Error(errorText(err));
    }
    return Status::Ok();
  }

  Status nextStream() {
    int err = BZ_OK;
    void* unused = nullptr;
    int n_unused = 0;
    BZ2_bzReadGetUnused(&err, bz_, &unused, &n_unused);
    if (err != BZ_OK) return Status::Error(errorText(err));
    const auto* bytes = static_cast<const char*>(unused);
    std::vector<char> left(bytes, bytes + n_unused);
    closeStream();
    unused_ = std::move(left);
    return Status::Ok();
  }

  void closeStream() {
    if (bz_ == nullptr) return;
    int err = BZ_OK;
    BZ2_bzReadClose(&err, bz_);
    bz_ = nullptr;
  }

  FileHandle file_;
  BZFILE* bz_ = nullptr;
  std::vector<char> unused_;
  bool started_ = false;
  bool done_ = false;
};

class MemorySource : public ByteSource {
 public:
  explicit MemorySource(std::string text) : text_(std::move(text)) {}
  Result<std::size_t> read(char* out, std::size_t size) override {
    const std::size_t n = std::min(size, text_.size() - pos_);
    std::memcpy(out, text_.data() + pos_, n);
    pos_ += n;
    return n;
  }

 private:
  std::string text_;
  std::size_t pos_ = 0;
};

struct Opened {
  std::unique_ptr<ByteSource> bytes;
  Compression compression = Compression::kNone;
};

// Opens `path` and picks the decoder from its first bytes. Errors name the path.
Result<Opened> openBytes(const std::filesystem::path& path) {
  const std::string prefix = "cannot read '" + path.string() + "': ";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::Error(prefix + "no such file");
  if (std::filesystem::is_directory(path, ec)) return Status::Error(prefix + "it is a directory");
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return Status::Error(prefix + systemError("cannot open it"));
  unsigned char magic[3] = {0, 0, 0};
  const std::size_t n = std::fread(magic, 1, sizeof(magic), f);
  Opened out;
  if (n >= 2 && magic[0] == 0x1f && magic[1] == 0x8b) {
    std::fclose(f);
    errno = 0;
    gzFile gz = gzopen(path.c_str(), "rb");
    if (gz == nullptr) return Status::Error(prefix + systemError("zlib cannot open it"));
    out.bytes = std::make_unique<GzipSource>(gz);
    out.compression = Compression::kGzip;
    return out;
  }
  std::rewind(f);
  if (n == 3 && magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') {
    out.bytes = std::make_unique<Bzip2Source>(f);
    out.compression = Compression::kBzip2;
  } else {
    out.bytes = std::make_unique<PlainSource>(f);
  }
  return out;
}

}  // namespace

namespace {
constexpr core::EnumName<Compression> kCompressionNames[] = {
    {Compression::kNone, "plain"}, {Compression::kGzip, "gzip"}, {Compression::kBzip2, "bzip2"}};
}  // namespace

const char* compressionName(Compression compression) {
  return core::enumName(kCompressionNames, compression);
}

LineSource::LineSource(std::unique_ptr<ByteSource> bytes, std::string name, Compression compression)
    : bytes_(std::move(bytes)), name_(std::move(name)), compression_(compression) {}
LineSource::LineSource(LineSource&&) noexcept = default;
LineSource& LineSource::operator=(LineSource&&) noexcept = default;
LineSource::~LineSource() = default;

Result<LineSource> LineSource::open(const std::filesystem::path& path) {
  auto opened = openBytes(path);
  if (!opened.ok()) return opened.status();
  return LineSource(std::move(opened->bytes), path.filename().string(), opened->compression);
}

Result<LineSource> LineSource::openPlain(const std::filesystem::path& path) {
  auto lines = open(path);
  if (lines.ok() && lines->compression() != Compression::kNone) {
    return Status::Error(lines->name() + " is " + compressionName(lines->compression()) +
                         "-compressed; this reader seeks into its files, which needs plain text");
  }
  return lines;
}

LineSource LineSource::fromText(std::string text, std::string name) {
  return LineSource(std::make_unique<MemorySource>(std::move(text)), std::move(name),
                    Compression::kNone);
}

std::string LineSource::where() const { return name_ + ":" + std::to_string(line_number_) + ": "; }

Status LineSource::refill() {
  // Keep the unread tail (a partial line) and append the next chunk.
  buffer_start_ += pos_;
  buffer_.erase(0, pos_);
  pos_ = 0;
  const std::size_t old = buffer_.size();
  buffer_.resize(old + kChunk);
  auto n = bytes_->read(buffer_.data() + old, kChunk);
  if (!n.ok()) {
    buffer_.resize(old);
    return Status::Error(name_ + ":" + std::to_string(line_number_ + 1) + ": " + n.error());
  }
  buffer_.resize(old + *n);
  if (*n == 0) eof_ = true;
  return Status::Ok();
}

Result<bool> LineSource::next(std::string* line) {
  std::size_t scanned = pos_;
  std::size_t end = std::string::npos;
  while (true) {
    end = buffer_.find('\n', scanned);
    if (end != std::string::npos || eof_) break;
    scanned = buffer_.size() - pos_;  // relative: refill moves the tail to 0
    if (Status s = refill(); !s) return s;
  }
  if (end == std::string::npos) {
    end = buffer_.size();
    if (end == pos_) return false;  // the data ended with '\n' (or is empty)
  }
  ++line_number_;
  std::size_t begin = pos_;
  line_offset_ = buffer_start_ + begin;
  if (first_) {
    first_ = false;
    if (buffer_.compare(begin, 3, "\xEF\xBB\xBF") == 0) begin += 3;
  }
  const std::size_t next_pos = end < buffer_.size() ? end + 1 : end;
  if (end > begin && buffer_[end - 1] == '\r') --end;
  line->assign(buffer_, begin, end - begin);
  pos_ = next_pos;
  if (const std::size_t nul = line->find('\0'); nul != std::string::npos) {
    return Status::Error(where() + "NUL byte at column " + std::to_string(nul + 1) +
                         " (a binary file, or text in UTF-16?)");
  }
  return true;
}

Result<std::string> readWholeFile(const std::filesystem::path& path) {
  auto opened = openBytes(path);
  if (!opened.ok()) return opened.status();
  std::string content;
  std::vector<char> buf(kChunk);
  while (true) {
    auto n = opened->bytes->read(buf.data(), buf.size());
    if (!n.ok()) return Status::Error("cannot read '" + path.string() + "': " + n.error());
    if (*n == 0) break;
    content.append(buf.data(), *n);
  }
  return content;
}

}  // namespace omnimapper::io
