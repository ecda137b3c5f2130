#include "omnimapper/core/base/timestamp.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace omnimapper::core {

std::string Timestamp::toString() const {
  // Integer arithmetic, so the printed value is exact (no double rounding).
  const std::int64_t abs_ns = ns_ < 0 ? -ns_ : ns_;
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%" PRId64 ".%09" PRId64, ns_ < 0 ? "-" : "",
                abs_ns / 1000000000, abs_ns % 1000000000);
  return buf;
}

}  // namespace omnimapper::core
