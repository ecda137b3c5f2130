// OrderPolicy: what every time-stamped text reader (trajectories, csv_log,
// tum_rgbd, pcd_sequence, kaist, carmen) does when the stamps of a file are
// not strictly increasing, and applyOrderPolicy(), the one implementation of
// that rule over a vector of records.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

enum class OrderPolicy {
  kFail,     ///< an unsorted or duplicate stamp is an error naming its line (default)
  kSkip,     ///< drop every record whose stamp is not after the last kept one
  kReorder,  ///< sort by stamp (stable), then drop later duplicates
};
/// "fail", "skip" or "reorder".
const char* orderPolicyName(OrderPolicy policy);
/// Inverse of orderPolicyName(); the error lists the known names.
core::Result<OrderPolicy> parseOrderPolicy(const std::string& name);

struct OrderCounts {
  std::size_t dropped_unsorted = 0;
  std::size_t dropped_duplicates = 0;
  std::size_t reordered = 0;  ///< records that kReorder moved
  std::string first_problem;  ///< the first dropped record, for the log line
};

/// What a time-stamped reader dropped or moved under its error_policy: the
/// counts every reader's stats struct starts with (they derive from it).
struct RecordDropCounts {
  std::size_t malformed_skipped = 0;   ///< malformed records dropped (skip/reorder)
  std::size_t dropped_unsorted = 0;    ///< records before the previous stamp (skip)
  std::size_t dropped_duplicates = 0;  ///< repeated stamps (skip/reorder)
  std::size_t reordered = 0;           ///< records moved by reorder

  /// Adds what applyOrderPolicy() did.
  void add(const OrderCounts& c) {
    dropped_unsorted += c.dropped_unsorted;
    dropped_duplicates += c.dropped_duplicates;
    reordered += c.reordered;
  }
};

/// The kFail message: "<where>timestamp <t> s repeats|is before the one
/// <previous> (<t_prev> s); stamps must increase (error_policy: skip or
/// reorder)", `previous` naming the earlier record ("at line 3", "of 11.pcd").
std::string unsortedStampError(const std::string& where, const std::string& stamp, bool duplicate,
                               const std::string& previous, const std::string& previous_stamp);

/// Applies `policy` to `records` (each with a `stamp` member, in file order);
/// afterwards they are strictly increasing in stamp. kFail: error
/// `fail(r, previous, duplicate)` at the first stamp not after its
/// predecessor; kSkip: such records are dropped; kReorder: stable sort, later
/// duplicates dropped. `where(r)` prefixes the first dropped record's note
/// ("rgb.txt:12: "). Drops and moves are added to `*counts`.
template <typename Record, typename Where, typename Fail>
core::Status applyOrderPolicyWith(std::vector<Record>& records, OrderPolicy policy,
                                  const Where& where, const Fail& fail, OrderCounts* counts) {
  auto note = [&](const Record& r, const char* what) {
    if (counts->first_problem.empty()) {
      counts->first_problem = where(r) + what + " stamp " + r.stamp.toString();
    }
  };
  if (policy == OrderPolicy::kReorder) {
    std::vector<std::size_t> order(records.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return records[a].stamp < records[b].stamp;
    });
    std::vector<Record> sorted;
    sorted.reserve(records.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const Record& r = records[order[k]];
      if (!sorted.empty() && r.stamp == sorted.back().stamp) {
        ++counts->dropped_duplicates;
        note(r, "duplicate");
        continue;
      }
      if (order[k] != k) ++counts->reordered;
      sorted.push_back(r);
    }
    records = std::move(sorted);
    return core::Status::Ok();
  }
  std::vector<Record> kept;
  kept.reserve(records.size());
  for (const Record& r : records) {
    if (!kept.empty() && r.stamp <= kept.back().stamp) {
      const bool dup = r.stamp == kept.back().stamp;
      if (policy == OrderPolicy::kFail) return core::Status::Error(fail(r, kept.back(), dup));
      ++(dup ? counts->dropped_duplicates : counts->dropped_unsorted);
      note(r, dup ? "duplicate" : "unsorted");
      continue;
    }
    kept.push_back(r);
  }
  records = std::move(kept);
  return core::Status::Ok();
}

/// applyOrderPolicyWith() with the common kFail message: `error_prefix` +
/// unsortedStampError(where(r), ..., ref(previous), ...); `ref(r)` names a
/// record after "the one" ("of line 12", "at line 12").
template <typename Record, typename Where, typename Ref>
core::Status applyOrderPolicy(std::vector<Record>& records, OrderPolicy policy,
                              const std::string& error_prefix, const Where& where, const Ref& ref,
                              OrderCounts* counts) {
  const auto fail = [&](const Record& r, const Record& prev, bool dup) {
    return error_prefix +
           unsortedStampError(where(r), r.stamp.toString(), dup, ref(prev), prev.stamp.toString());
  };
  return applyOrderPolicyWith(records, policy, where, fail, counts);
}

}  // namespace omnimapper::io
