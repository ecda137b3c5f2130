// A sanity check of a PCD file's header against the file's size, before a
// PCD library reads it: PCL sizes its buffer from the header's POINTS (or
// WIDTH x HEIGHT), so a corrupt or hostile header ("POINTS 4000000000")
// makes it allocate gigabytes and fail with std::bad_alloc. This reads the
// header lines only (up to DATA) and refuses a point count the file's bytes
// cannot hold, with a message naming the file and both numbers. A SIZE other
// than 1, 2, 4 or 8 bytes is refused too: PCL multiplies it into the buffer
// it allocates before it checks it.
//
// Bytes a point needs at least: binary, the sum of SIZE x COUNT of the fields;
// ascii, two characters per value ("0 "); binary_compressed, the same as binary
// divided by 100 (LZF cannot compress more than that); without a DATA line,
// that lenient bound too (PCL allocates from POINTS all the same). A header
// this cannot parse is left to the PCD reader, which names its own error.
//
// Threads: a pure function of the file.
#pragma once

#include <cstdint>
#include <filesystem>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

/// OK when the header's point count fits the file (or the header is not one
/// this check understands); an error "<file>: the header declares N points
/// (M bytes of point data), but the file has only B bytes", or "<file>: line
/// L: SIZE S is not 1, 2, 4 or 8 bytes", otherwise.
core::Status checkPcdPointCount(const std::filesystem::path& path);

}  // namespace omnimapper::io
