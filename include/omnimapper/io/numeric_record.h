// NumericRecord: the raw data of one line of a numeric text log (a CSV row),
// the named numbers that follow the timestamp. Readers of simple logs
// (csv_log) hand it out; plugins look columns up by name, so a column order
// is never hard-coded ("x", "y", "theta"; "v", "omega"; "sigma").
//
// The column names are shared by every record of one file. Immutable once
// built; safe to read from any thread.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"

namespace omnimapper::io {

class NumericRecord : public core::RawData {
 public:
  using Columns = std::shared_ptr<const std::vector<std::string>>;

  /// `values` has one entry per column name (the time column excluded).
  NumericRecord(Columns columns, std::vector<double> values)
      : columns_(std::move(columns)), values_(std::move(values)) {}

  const std::vector<std::string>& columns() const { return *columns_; }
  const std::vector<double>& values() const { return values_; }
  /// The value of column `name`; nullopt when the file has no such column.
  std::optional<double> get(const std::string& name) const;
  bool has(const std::string& name) const { return get(name).has_value(); }

  std::size_t byteSize() const override {
    return sizeof(*this) + values_.capacity() * sizeof(double);
  }

 private:
  Columns columns_;
  std::vector<double> values_;
};

}  // namespace omnimapper::io
