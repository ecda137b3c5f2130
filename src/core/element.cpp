#include "omnimapper/core/data/element.h"

namespace omnimapper::core {

std::string ElementLocation::toString() const {
  std::string s = path.empty() ? std::string("<stream>") : path;
  if (line != kUnset) s += ":" + std::to_string(line);
  if (byte_offset != kUnset) s += "@" + std::to_string(byte_offset);
  if (index != kUnset) s += "#" + std::to_string(index);
  return s;
}

}  // namespace omnimapper::core
