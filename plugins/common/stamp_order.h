// The io::OrderPolicy rule of the text-log readers (csv_log's), shared by the
// dataset reader plugins (private: not installed). Records arrive in file
// order; afterwards they are strictly increasing in stamp.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins::detail {

struct OrderCounts {
  std::size_t dropped_unsorted = 0;
  std::size_t dropped_duplicates = 0;
  std::size_t reordered = 0;
  std::string first_problem;  ///< the first dropped record, for the log line
};

/// Applies `policy` to `records` (each with a `stamp` member). `where(r)` is
/// the message prefix of a record ("rgb.txt:12: "), `ref(r)` a short name of it
/// ("line 12"); `error_prefix` starts the kFail error ("tum_rgbd: "). kFail: error at the first
/// stamp not after its predecessor; kSkip: such records are dropped; kReorder: stable sort, later
/// duplicates dropped.
template <typename Record, typename Where, typename Ref>
core::Status applyOrderPolicy(std::vector<Record>& records, io::OrderPolicy policy,
                              const std::string& error_prefix, const Where& where, const Ref& ref,
                              OrderCounts* counts) {
  auto note = [&](const Record& r, const char* what) {
    if (counts->first_problem.empty()) {
      counts->first_problem = where(r) + what + " stamp " + r.stamp.toString();
    }
  };
  if (policy == io::OrderPolicy::kReorder) {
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
      const Record& prev = kept.back();
      const bool dup = r.stamp == prev.stamp;
      if (policy == io::OrderPolicy::kFail) {
        return core::Status::Error(error_prefix + where(r) + "timestamp " + r.stamp.toString() +
                                   " s " + (dup ? "repeats" : "is before") + " the one of " +
                                   ref(prev) + " (" + prev.stamp.toString() +
                                   " s); stamps must increase (error_policy: skip or reorder)");
      }
      ++(dup ? counts->dropped_duplicates : counts->dropped_unsorted);
      note(r, dup ? "duplicate" : "unsorted");
      continue;
    }
    kept.push_back(r);
  }
  records = std::move(kept);
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins::detail
