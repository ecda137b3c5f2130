#include "png_writer.h"

#include <zlib.h>

namespace omnimapper::plugins::detail {

namespace {

// PNG stores every integer big-endian (PNG spec, sec. 7.1).
void putU32(std::string& out, std::uint32_t v) {
  out += static_cast<char>((v >> 24) & 0xff);
  out += static_cast<char>((v >> 16) & 0xff);
  out += static_cast<char>((v >> 8) & 0xff);
  out += static_cast<char>(v & 0xff);
}

// A chunk is length, type, data, and the CRC-32 of type + data (sec. 5.3);
// zlib's crc32 is the same CRC (ISO 3309 polynomial, sec. 5.5).
void putChunk(std::string& out, const char type[4], const std::string& data) {
  putU32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  const auto* bytes = reinterpret_cast<const Bytef*>(out.data() + start);
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), bytes, static_cast<uInt>(out.size() - start));
  putU32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

core::Result<std::string> encodePngGray8(std::uint32_t width, std::uint32_t height,
                                         const std::vector<std::uint8_t>& pixels) {
  if (width == 0 || height == 0) return core::Status::Error("PNG: empty image");
  if (pixels.size() != static_cast<std::size_t>(width) * height) {
    return core::Status::Error("PNG: " + std::to_string(pixels.size()) + " pixels for a " +
                               std::to_string(width) + " x " + std::to_string(height) + " image");
  }
  // IHDR (sec. 11.2.2): bit depth 8, colour type 0 (greyscale), deflate,
  // adaptive filtering, no interlace.
  std::string ihdr;
  putU32(ihdr, width);
  putU32(ihdr, height);
  ihdr += static_cast<char>(8);
  ihdr += std::string(4, '\0');

  // Scanlines each start with their filter type; 0 (None) keeps the encoder
  // trivial and still compresses a map's long runs of equal pixels well.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(height) * (width + 1));
  for (std::uint32_t row = 0; row < height; ++row) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(pixels.data()) + static_cast<std::size_t>(row) * width,
               width);
  }
  // IDAT holds one zlib stream (RFC 1950), which is what compress2 writes.
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string idat(size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(idat.data()), &size,
                           reinterpret_cast<const Bytef*>(raw.data()),
                           static_cast<uLong>(raw.size()), Z_DEFAULT_COMPRESSION);
  if (rc != Z_OK)
    return core::Status::Error("PNG: zlib compress2 failed (" + std::to_string(rc) + ")");
  idat.resize(size);

  std::string png("\x89PNG\r\n\x1a\n", 8);  // signature (sec. 5.2)
  putChunk(png, "IHDR", ihdr);
  putChunk(png, "IDAT", idat);
  putChunk(png, "IEND", std::string());
  return png;
}

}  // namespace omnimapper::plugins::detail
