#include "omnimapper/io/numeric_record.h"

namespace omnimapper::io {

std::optional<double> NumericRecord::get(const std::string& name) const {
  const std::vector<std::string>& cols = *columns_;
  for (std::size_t k = 0; k < cols.size() && k < values_.size(); ++k) {
    if (cols[k] == name) return values_[k];
  }
  return std::nullopt;
}

}  // namespace omnimapper::io
