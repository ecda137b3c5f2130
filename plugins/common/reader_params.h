// Helpers for plugin parameters read by hand (the dataset readers, whose
// parameters do not have a ParamSchema yet) and for enum-valued parameters
// read through one core::EnumName table, so the spellings a plugin accepts
// and the names it prints (core::enumName on the same table) are written
// once. Private: not installed, included by plugin .cpp files only.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/text_fields.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "plugin_params.h"

namespace omnimapper::plugins::detail {

/// The (name, value) list ParamSchema::choice() takes, from the enum's name table.
template <class E, std::size_t N>
std::vector<std::pair<std::string, E>> choicesOf(const core::EnumName<E> (&table)[N]) {
  std::vector<std::pair<std::string, E>> choices;
  for (const core::EnumName<E>& entry : table) choices.emplace_back(entry.name, entry.value);
  return choices;
}

/// The enum parameter `key` (default `fallback`), spelled as one of `table`'s
/// names; the error names the key, its line and the canonical names. For the
/// dataset readers, whose parameters do not have a ParamSchema yet.
template <class E, std::size_t N>
core::Result<E> getEnumParam(const core::ParameterMap& p, const std::string& key,
                             const core::EnumName<E> (&table)[N], E fallback) {
  auto text = p.getString(key, core::enumName(table, fallback));
  if (!text.ok()) return text.status();
  for (const core::EnumName<E>& entry : table) {
    if (*text == entry.name) return entry.value;
  }
  return core::Status::Error(p.describeKey(key) + ": '" + *text + "' is not one of " +
                             core::joinNames(core::canonicalNames(table), ", "));
}

/// Reads a dataset reader's parameters into its options struct, one line a
/// key; each key's default is the field's value before the read (the
/// options' documented default). The first error stops it (later reads do
/// nothing) and is status():
///   detail::ParamReader r(p);
///   r.text("sensor", &o.sensor);
///   r.real("max_time_gap", &o.max_time_gap, 0.0, 1e6, false);
///   r.flag("cloud", &o.cloud);
///   if (!r.ok()) return r.status();
class ParamReader {
 public:
  explicit ParamReader(const core::ParameterMap& params) : p_(params) {}

  void text(const std::string& key, std::string* field) {
    if (ok()) take(p_.getString(key, *field), field);
  }
  void text(const std::string& key, std::filesystem::path* field) {
    if (ok()) take(p_.getString(key, field->string()), field);
  }
  void flag(const std::string& key, bool* field) {
    if (ok()) take(p_.getBool(key, *field), field);
  }
  /// A number in (lo, hi], or [lo, hi] with `closed_low` (getDoubleInRange).
  void real(const std::string& key, double* field, double lo, double hi, bool closed_low) {
    if (ok()) take(getDoubleInRange(p_, key, *field, lo, hi, closed_low), field);
  }
  /// One of `table`'s names (getEnumParam).
  template <class E, std::size_t N>
  void choice(const std::string& key, const core::EnumName<E> (&table)[N], E* field) {
    if (ok()) take(getEnumParam(p_, key, table, *field), field);
  }

  bool ok() const { return status_.ok(); }
  const core::Status& status() const { return status_; }

 private:
  template <class T, class Field>
  void take(core::Result<T> value, Field* field) {
    if (value.ok()) {
      *field = std::move(value).value();
    } else {
      status_ = value.status();
    }
  }

  const core::ParameterMap& p_;
  core::Status status_;
};

}  // namespace omnimapper::plugins::detail
