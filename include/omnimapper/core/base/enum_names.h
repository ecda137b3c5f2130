// One name table per enum, read in both directions: enumName() for printing
// (configs, JSON reports, logs) and parseEnum() for reading a config value or
// a command-line option. A table replaces the pair of hand-written
// switch/if-chains every enum used to carry, so the accepted spellings and
// the spelling printed back can never drift apart.
//
//   inline constexpr core::EnumName<OrderPolicy> kOrderPolicyNames[] = {
//       {OrderPolicy::kFail, "fail"}, {OrderPolicy::kSkip, "skip"}, ...};
//   enumName(kOrderPolicyNames, policy)              -> "fail"
//   parseEnum(kOrderPolicyNames, text, "order policy") -> OrderPolicy or
//       "unknown order policy 'skp'; known: fail, skip, reorder (did you mean 'skip'?)"
//
// Aliases: a value may appear more than once; the first entry is its
// canonical name (the one enumName() prints and the error lists), later ones
// are accepted spellings only (e.g. "lm" for levenberg_marquardt).
//
// Threads: pure functions over constant tables.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// "unknown <what> '<text>'; known: a, b, c" plus a did-you-mean hint when
/// `text` is close to one of `known`.
Status unknownNameError(const std::string& what, const std::string& text,
                        const std::vector<std::string>& known);

/// The canonical names of `table` (first entry of each value), in table order.
template <class E, std::size_t N>
std::vector<std::string> canonicalNames(const EnumName<E> (&table)[N]) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < N; ++i) {
    bool alias = false;
    for (std::size_t j = 0; j < i; ++j) alias = alias || table[j].value == table[i].value;
    if (!alias) names.emplace_back(table[i].name);
  }
  return names;
}

/// The canonical name of `value`; `fallback` when the table lacks it.
template <class E, std::size_t N>
constexpr const char* enumName(const EnumName<E> (&table)[N], E value, const char* fallback = "?") {
  for (const EnumName<E>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return fallback;
}

/// The value `text` spells (exact, case-sensitive), or the unknownNameError.
template <class E, std::size_t N>
Result<E> parseEnum(const EnumName<E> (&table)[N], const std::string& text, const char* what) {
  for (const EnumName<E>& entry : table) {
    if (text == entry.name) return entry.value;
  }
  return unknownNameError(what, text, canonicalNames(table));
}

}  // namespace omnimapper::core
