// ParamSchema: the one declaration of a plugin's parameters. Each option is
// declared once -- key, target field in the options struct, type, unit, range,
// default (read from a default-constructed struct) and one line of doc -- and
// the same declaration yields
//   - the known-key check with "did you mean" (checkKnownKeys),
//   - reading a ParameterMap into the options struct (read): missing keys keep
//     the struct's default; a wrong type or a value out of range is an error
//     naming "context.key (line N)", the value and the expected range + unit,
//   - the same range checks on a struct built in code (check), for the
//     options' validate(), which then adds only the rules that involve two keys,
//   - the documentation table (table().markdown(); docs/plugins/<type>.md
//     holds it, a unit test keeps the two equal, `omnimapper plugins
//     --describe TYPE` prints it).
//
//   static const core::ParamSchema<GpsOptions>& schema() {
//     static const auto s = core::ParamSchema<GpsOptions>("gps")
//         .names("sensors", &GpsOptions::sensors, "sensor ids of the fixes (set by the runner)")
//         .real("sigma", &GpsOptions::sigma, core::ParamRange::openLow(0, 1e6), "m",
//               "standard deviation of x and y when the fix has none");
//     return s;
//   }
//
// A field is a pointer to member (&Options::sigma) or, for nested members, a
// callable returning a reference ([](Options& o) -> double& { return o.icp.trim_fraction; }).
// Angles are declared in degrees and stored in radians (angleDeg).
// Numbers in messages and tables are printed %g-style ("0.05", "1e+06", "inf").
//
// Thread-safety: build once (a function-local static), then use from any
// thread: every const member is safe concurrently. Plain value type.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "omnimapper/core/base/param_range.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/parameter_map.h"

namespace omnimapper::core {

/// One documented parameter: a row of the docs table.
struct ParamDoc {
  std::string key;
  std::string type;           ///< "number", "integer", "bool", "string", "list of names", ...
  std::string default_value;  ///< as written in a config; "" when there is none
  std::string unit;           ///< "m", "deg", "s", ... or ""
  std::string range;          ///< "(0, 1e+06]", "one of: a, b", ... or ""
  std::string description;
};

/// The documentation of a plugin type's parameters (what the registry keeps).
struct ParamTable {
  std::vector<ParamDoc> rows;

  /// The Markdown table, one line per row, ending in a newline:
  ///   | parameter | type | default | unit | range | description |
  std::string markdown() const;
  std::vector<std::string> keys() const;
};

/// "context.key (line N): <value> is out of range <range>[ <unit>]".
std::string outOfRangeMessage(const ParameterMap& p, const std::string& key, double value,
                              const ParamRange& range, const std::string& unit);

template <typename Options>
class ParamSchema {
 public:
  /// `owner` names the plugin type in check() messages ("scan_matcher_2d").
  explicit ParamSchema(std::string owner) : owner_(std::move(owner)) {}

  /// A real number stored as is.
  template <typename Field>
  ParamSchema& real(std::string key, Field field, ParamRange range, std::string unit,
                    std::string doc) {
    return number(std::move(key), accessor<double>(field), 1.0, range, std::move(unit),
                  std::move(doc));
  }
  /// An angle written in degrees, stored in radians; `range` is in degrees.
  template <typename Field>
  ParamSchema& angleDeg(std::string key, Field field, ParamRange range, std::string doc) {
    return number(std::move(key), accessor<double>(field), kRadPerDeg, range, "deg",
                  std::move(doc));
  }
  /// An integer in [lo, hi] stored in an int.
  template <typename Field>
  ParamSchema& integer(std::string key, Field field, int lo, int hi, std::string doc);
  template <typename Field>
  ParamSchema& flag(std::string key, Field field, std::string doc);
  /// A string stored as is.
  template <typename Field>
  ParamSchema& text(std::string key, Field field, std::string doc);
  /// A file or folder path stored in a std::filesystem::path.
  template <typename Field>
  ParamSchema& path(std::string key, Field field, std::string doc);
  /// A comma-separated list of names ("a, b") stored as a vector<string>.
  template <typename Field>
  ParamSchema& names(std::string key, Field field, std::string doc);
  /// One of a fixed set of words, stored as the matching value (an enum).
  template <typename Field, typename Value>
  ParamSchema& choice(std::string key, Field field,
                      std::vector<std::pair<std::string, Value>> choices, std::string doc);
  /// A comma-separated subset of words, each switching one bool field on
  /// ("formats: tum,kitti"); at least one must be given.
  ParamSchema& flagSet(std::string key, std::vector<std::pair<std::string, bool Options::*>> flags,
                       std::string doc);

  /// Anything else (a robust kernel, a vector of 2 or 3 numbers): `read` is
  /// called only when the key is present and reports its own errors (with
  /// p.describeKey(key)); `default_of` renders the default for the docs.
  struct Custom {
    std::string type;
    std::string unit;
    std::string range;
    std::function<std::string(const Options&)> default_of;
    std::function<Status(const ParameterMap&, const std::string& key, Options&)> read;
  };
  ParamSchema& custom(std::string key, Custom spec, std::string doc);

  /// Every declared key, in declaration order.
  std::vector<std::string> keys() const;
  /// Error naming the first unknown key of `p` (with a did-you-mean).
  Status checkKnownKeys(const ParameterMap& p) const { return p.checkKnownKeys(keys()); }
  /// Checks the keys, then reads every present key into a copy of `defaults`.
  Result<Options> read(const ParameterMap& p, Options defaults = Options()) const;
  /// The range checks on a struct made in code: "<owner>: <key> = <v> is
  /// out of range <range> <unit>" for the first field outside its range,
  /// whose key goes to `failed_key` when given.
  Status check(const Options& o, std::string* failed_key = nullptr) const;
  /// The docs table, defaults taken from a default-constructed Options.
  ParamTable table() const;

 private:
  static constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

  struct Entry {
    ParamDoc doc;  ///< default_value filled in by table()
    std::function<std::string(const Options&)> default_of;
    std::function<Status(const ParameterMap&, const std::string&, Options&)> read;
    std::function<Status(const Options&)> check;  ///< may be empty
  };

  template <typename T, typename Field>
  static std::function<T&(Options&)> accessor(Field field) {
    if constexpr (std::is_member_object_pointer_v<Field>) {
      return [field](Options& o) -> T& { return o.*field; };
    } else {
      return std::function<T&(Options&)>(field);
    }
  }
  template <typename T>
  static const T& get(const std::function<T&(Options&)>& f, const Options& o) {
    return f(const_cast<Options&>(o));  // the accessor only selects a member
  }

  ParamSchema& number(std::string key, std::function<double&(Options&)> field, double scale,
                      ParamRange range, std::string unit, std::string doc);
  ParamSchema& add(ParamDoc doc, Entry entry);
  /// An entry without a range: `read(p, key)` gives a Result, `convert` turns
  /// its value into the field's, `show` renders the field for the docs.
  template <typename T, typename Read, typename Convert, typename Show>
  ParamSchema& plain(std::string key, std::function<T&(Options&)> field, std::string type,
                     Read read, Convert convert, Show show, std::string doc);

  std::string owner_;
  std::vector<Entry> entries_;
};

// ---- implementation -----------------------------------------------------------------------

namespace detail {
/// "a, b,c" -> {"a", "b", "c"} (blanks trimmed, empty items dropped).
std::vector<std::string> splitNames(const std::string& text);
std::string joinNames(const std::vector<std::string>& names, const std::string& separator);
/// "context.key (line N): unknown <what> '<word>'; did you mean '<best>'? (expected a, b, c)".
std::string unknownWordMessage(const ParameterMap& p, const std::string& key,
                               const std::string& word, const std::vector<std::string>& expected,
                               const std::string& what);
}  // namespace detail

template <typename Options>
ParamSchema<Options>& ParamSchema<Options>::add(ParamDoc doc, Entry entry) {
  entry.doc = std::move(doc);
  entries_.push_back(std::move(entry));
  return *this;
}

template <typename Options>
ParamSchema<Options>& ParamSchema<Options>::number(std::string key,
                                                   std::function<double&(Options&)> field,
                                                   double scale, ParamRange range, std::string unit,
                                                   std::string doc) {
  Entry e;
  e.default_of = [field, scale](const Options& o) { return formatNumber(get(field, o) / scale); };
  e.read = [field, scale, range, unit](const ParameterMap& p, const std::string& k, Options& o) {
    auto v = p.getDouble(k);
    if (!v.ok()) return v.status();
    if (!range.contains(*v)) return Status::Error(outOfRangeMessage(p, k, *v, range, unit));
    field(o) = *v * scale;
    return Status::Ok();
  };
  e.check = [owner = owner_, key, field, scale, range, unit](const Options& o) {
    return checkRange(owner + ": " + key, get(field, o) / scale, range, unit);
  };
  return add({key, "number", "", unit, range.toString(), std::move(doc)}, std::move(e));
}

template <typename Options>
template <typename Field>
ParamSchema<Options>& ParamSchema<Options>::integer(std::string key, Field f, int lo, int hi,
                                                    std::string doc) {
  const auto field = accessor<int>(f);
  const ParamRange range = ParamRange::closed(lo, hi);
  Entry e;
  e.default_of = [field](const Options& o) { return std::to_string(get(field, o)); };
  e.read = [field, range](const ParameterMap& p, const std::string& k, Options& o) {
    auto v = p.getInt(k);
    if (!v.ok()) return v.status();
    if (!range.contains(static_cast<double>(*v))) {
      return Status::Error(outOfRangeMessage(p, k, static_cast<double>(*v), range, ""));
    }
    field(o) = static_cast<int>(*v);
    return Status::Ok();
  };
  e.check = [owner = owner_, key, field, range](const Options& o) {
    const int v = get(field, o);
    if (range.contains(v)) return Status::Ok();
    return Status::Error(owner + ": " + key + " = " + std::to_string(v) + " is out of range " +
                         range.toString());
  };
  return add({key, "integer", "", "", range.toString(), std::move(doc)}, std::move(e));
}

template <typename Options>
template <typename T, typename Read, typename Convert, typename Show>
ParamSchema<Options>& ParamSchema<Options>::plain(std::string key,
                                                  std::function<T&(Options&)> field,
                                                  std::string type, Read read, Convert convert,
                                                  Show show, std::string doc) {
  Entry e;
  e.default_of = [field, show](const Options& o) { return std::string(show(get(field, o))); };
  e.read = [field, read, convert](const ParameterMap& p, const std::string& k, Options& o) {
    auto v = read(p, k);
    if (!v.ok()) return v.status();
    field(o) = convert(*v);
    return Status::Ok();
  };
  return add({key, std::move(type), "", "", "", std::move(doc)}, std::move(e));
}

namespace detail {
inline Result<bool> readBool(const ParameterMap& p, const std::string& key) {
  return p.getBool(key);
}
inline Result<std::string> readString(const ParameterMap& p, const std::string& key) {
  return p.getString(key);
}
/// Returns its argument (a plain copy into the field, or the default as text).
struct Same {
  template <typename T>
  const T& operator()(const T& v) const {
    return v;
  }
};
}  // namespace detail

template <typename Options>
template <typename Field>
ParamSchema<Options>& ParamSchema<Options>::flag(std::string key, Field f, std::string doc) {
  const auto show = [](bool b) { return b ? "true" : "false"; };
  return plain(std::move(key), accessor<bool>(f), "bool", detail::readBool, detail::Same(), show,
               std::move(doc));
}

template <typename Options>
template <typename Field>
ParamSchema<Options>& ParamSchema<Options>::text(std::string key, Field f, std::string doc) {
  return plain(std::move(key), accessor<std::string>(f), "string", detail::readString,
               detail::Same(), detail::Same(), std::move(doc));
}

template <typename Options>
template <typename Field>
ParamSchema<Options>& ParamSchema<Options>::path(std::string key, Field f, std::string doc) {
  const auto show = [](const std::filesystem::path& v) { return v.string(); };
  return plain(std::move(key), accessor<std::filesystem::path>(f), "path", detail::readString,
               detail::Same(), show, std::move(doc));
}

template <typename Options>
template <typename Field>
ParamSchema<Options>& ParamSchema<Options>::names(std::string key, Field f, std::string doc) {
  const auto show = [](const std::vector<std::string>& v) { return detail::joinNames(v, ","); };
  return plain(std::move(key), accessor<std::vector<std::string>>(f), "list of names",
               detail::readString, detail::splitNames, show, std::move(doc));
}

template <typename Options>
template <typename Field, typename Value>
ParamSchema<Options>& ParamSchema<Options>::choice(
    std::string key, Field f, std::vector<std::pair<std::string, Value>> choices, std::string doc) {
  const auto field = accessor<Value>(f);
  std::vector<std::string> words;
  for (const auto& c : choices) words.push_back(c.first);
  Entry e;
  e.default_of = [field, choices](const Options& o) {
    for (const auto& [word, value] : choices) {
      if (value == get(field, o)) return word;
    }
    return std::string();
  };
  e.read = [field, choices, words](const ParameterMap& p, const std::string& k, Options& o) {
    auto v = p.getString(k);
    if (!v.ok()) return v.status();
    for (const auto& [word, value] : choices) {
      if (word == *v) {
        field(o) = value;
        return Status::Ok();
      }
    }
    return Status::Error(detail::unknownWordMessage(p, k, *v, words, "value"));
  };
  return add({key, "string", "", "", "one of: " + detail::joinNames(words, ", "), std::move(doc)},
             std::move(e));
}

template <typename Options>
ParamSchema<Options>& ParamSchema<Options>::flagSet(
    std::string key, std::vector<std::pair<std::string, bool Options::*>> flags, std::string doc) {
  std::vector<std::string> words;
  for (const auto& c : flags) words.push_back(c.first);
  Entry e;
  e.default_of = [flags](const Options& o) {
    std::vector<std::string> on;
    for (const auto& [word, member] : flags) {
      if (o.*member) on.push_back(word);
    }
    return detail::joinNames(on, ",");
  };
  e.read = [flags, words](const ParameterMap& p, const std::string& k, Options& o) {
    auto v = p.getString(k);
    if (!v.ok()) return v.status();
    for (const auto& flag : flags) o.*(flag.second) = false;
    bool any = false;
    for (const std::string& word : detail::splitNames(*v)) {
      bool known = false;
      for (const auto& [w, member] : flags) {
        if (w == word) o.*member = known = true;
      }
      if (!known) {
        return Status::Error(detail::unknownWordMessage(p, k, word, words, "format"));
      }
      any = true;
    }
    if (!any) return Status::Error(p.describeKey(k) + ": no format given");
    return Status::Ok();
  };
  return add(
      {key, "list of names", "", "", "any of: " + detail::joinNames(words, ", "), std::move(doc)},
      std::move(e));
}

template <typename Options>
ParamSchema<Options>& ParamSchema<Options>::custom(std::string key, Custom spec, std::string doc) {
  Entry e;
  e.default_of = spec.default_of;
  e.read = spec.read;
  return add({key, spec.type, "", spec.unit, spec.range, std::move(doc)}, std::move(e));
}

template <typename Options>
std::vector<std::string> ParamSchema<Options>::keys() const {
  std::vector<std::string> out;
  out.reserve(entries_.size());
  for (const Entry& e : entries_) out.push_back(e.doc.key);
  return out;
}

template <typename Options>
Result<Options> ParamSchema<Options>::read(const ParameterMap& p, Options defaults) const {
  if (Status s = checkKnownKeys(p); !s) return s;
  for (const Entry& e : entries_) {
    if (!p.contains(e.doc.key)) continue;
    if (Status s = e.read(p, e.doc.key, defaults); !s) return s;
  }
  return defaults;
}

template <typename Options>
Status ParamSchema<Options>::check(const Options& o, std::string* failed_key) const {
  for (const Entry& e : entries_) {
    if (!e.check) continue;
    if (Status s = e.check(o); !s) {
      if (failed_key != nullptr) *failed_key = e.doc.key;
      return s;
    }
  }
  return Status::Ok();
}

template <typename Options>
ParamTable ParamSchema<Options>::table() const {
  const Options defaults{};
  ParamTable t;
  for (const Entry& e : entries_) {
    ParamDoc d = e.doc;
    if (e.default_of) d.default_value = e.default_of(defaults);
    t.rows.push_back(std::move(d));
  }
  return t;
}

}  // namespace omnimapper::core
