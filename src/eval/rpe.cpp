#include "omnimapper/eval/rpe.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::eval {

namespace {

constexpr double kRadToDeg = 57.295779513082320876798;  // 180 / pi

// Consecutive marks along a monotone "distance" d[] (path length or time): an index is
// marked when d has grown by >= delta since the last mark (since index 0 for the first).
// This is evo's consecutive rule of filter_pairs_by_path, which accumulates the same
// per-step increments and resets the sum at every mark.
std::vector<RpePair> pairsOfMarks(const std::vector<std::size_t>& ids) {
  std::vector<RpePair> pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) {
    pairs.push_back({ids[k - 1], ids[k]});
  }
  return pairs;
}

std::vector<RpePair> consecutiveMarks(const std::vector<double>& steps, double delta) {
  std::vector<std::size_t> ids;
  double accumulated = 0.0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    accumulated += steps[i];  // steps[0] == 0
    if (accumulated >= delta) {
      ids.push_back(i);
      accumulated = 0.0;
    }
  }
  return pairsOfMarks(ids);
}

// The same rule for time, on exact integer nanoseconds: summing per-step seconds in
// double would make ten steps of 0.1 s fall short of 1 s.
std::vector<RpePair> consecutiveTimeMarks(const std::vector<core::Timestamp>& stamps,
                                          std::int64_t delta_ns) {
  std::vector<std::size_t> ids;
  std::size_t anchor = 0;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (core::nanosecondsBetween(stamps[anchor], stamps[i]) >= delta_ns) {
      ids.push_back(i);
      anchor = i;
    }
  }
  return pairsOfMarks(ids);
}

// All pairs: for every i, the j > i whose cumulative distance from i is nearest to delta,
// if within [delta - tol, delta + tol]. The cumulative distance is monotone, so the
// nearest is one of the two neighbours of the binary-search position.
std::vector<RpePair> allPairsByDistance(const std::vector<double>& cumulative, double delta,
                                        double tol) {
  std::vector<RpePair> pairs;
  const std::size_t n = cumulative.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double target = cumulative[i] + delta;
    const auto it = std::lower_bound(cumulative.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                                     cumulative.end(), target);
    std::size_t best = n;
    double best_res = 0.0;
    const std::size_t hi = static_cast<std::size_t>(it - cumulative.begin());
    for (std::size_t j : {hi - 1, hi}) {
      if (j <= i || j >= n) {
        continue;
      }
      const double res = std::abs(cumulative[j] - target);
      if (best == n || res < best_res) {
        best = j;
        best_res = res;
      }
    }
    if (best != n && best_res <= tol) {
      pairs.push_back({i, best});
    }
  }
  return pairs;
}

}  // namespace

namespace {
constexpr core::EnumName<DeltaUnit> kDeltaUnitNames[] = {
    {DeltaUnit::kMeters, "m"},       {DeltaUnit::kSeconds, "s"},     {DeltaUnit::kFrames, "frames"},
    {DeltaUnit::kFrames, "f"},       {DeltaUnit::kMeters, "meters"}, {DeltaUnit::kMeters, "metres"},
    {DeltaUnit::kSeconds, "seconds"}};
}  // namespace

const char* deltaUnitName(DeltaUnit unit) { return core::enumName(kDeltaUnitNames, unit); }

core::Result<DeltaUnit> parseDeltaUnit(const std::string& name) {
  return core::parseEnum(kDeltaUnitNames, name, "delta unit");
}

std::string RpeOptions::validate() const {
  if (!(delta > 0.0) || !std::isfinite(delta)) {
    return "delta must be a positive number";
  }
  if (unit == DeltaUnit::kFrames && delta != std::floor(delta)) {
    return "delta in frames must be a whole number";
  }
  if (!(rel_tolerance >= 0.0) || !std::isfinite(rel_tolerance)) {
    return "rel_tolerance must be >= 0";
  }
  return {};
}

core::Result<std::vector<RpePair>> selectRpePairs(const std::vector<core::Pose3>& poses,
                                                  const std::vector<core::Timestamp>& stamps,
                                                  const RpeOptions& options) {
  if (const std::string err = options.validate(); !err.empty()) {
    return core::Status::Error("RPE: " + err);
  }
  const std::size_t n = poses.size();
  std::vector<RpePair> pairs;
  if (options.unit == DeltaUnit::kFrames) {
    const auto d = static_cast<std::size_t>(options.delta);
    if (options.all_pairs) {
      for (std::size_t i = 0; i + d < n; ++i) {
        pairs.push_back({i, i + d});
      }
    } else {
      for (std::size_t i = 0; i + d < n; i += d) {
        pairs.push_back({i, i + d});
      }
    }
  } else {
    if (options.unit == DeltaUnit::kSeconds && stamps.size() != n) {
      return core::Status::Error("RPE: " + std::to_string(stamps.size()) + " stamps for " +
                                 std::to_string(n) + " poses");
    }
    const bool metres = options.unit == DeltaUnit::kMeters;
    // Path length per step, or for time the elapsed time since the first pose (from exact
    // nanosecond differences).
    std::vector<double> steps(n, 0.0), cumulative(n, 0.0);
    for (std::size_t i = 1; i < n; ++i) {
      if (metres) {
        steps[i] = (poses[i].translation() - poses[i - 1].translation()).norm();
        cumulative[i] = cumulative[i - 1] + steps[i];
      } else {
        cumulative[i] = core::secondsBetween(stamps[0], stamps[i]);
      }
    }
    if (options.all_pairs) {
      pairs = allPairsByDistance(cumulative, options.delta, options.delta * options.rel_tolerance);
    } else if (metres) {
      pairs = consecutiveMarks(steps, options.delta);
    } else {
      pairs = consecutiveTimeMarks(stamps,
                                   static_cast<std::int64_t>(std::llround(options.delta * 1e9)));
    }
  }
  if (pairs.empty()) {
    return core::Status::Error("RPE: delta = " + std::to_string(options.delta) + " " +
                               deltaUnitName(options.unit) + " gives no pose pair among " +
                               std::to_string(n) + " poses; try a smaller delta" +
                               (options.all_pairs ? " or a larger tolerance" : ""));
  }
  return pairs;
}

core::Result<RpeResult> computeRpe(const MatchedPoses& poses, const RpeOptions& options) {
  auto pairs =
      selectRpePairs(options.pairs_from_reference ? poses.gt : poses.est, poses.stamps, options);
  if (!pairs.ok()) {
    return pairs.status();
  }
  RpeResult r;
  r.pairs = std::move(pairs).value();
  r.stamps.reserve(r.pairs.size());
  r.translation_errors.reserve(r.pairs.size());
  r.rotation_errors_deg.reserve(r.pairs.size());
  for (const RpePair& p : r.pairs) {
    // Sturm et al. 2012, eq. (1): E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j).
    const core::Pose3 q_rel = poses.gt[p.first].between(poses.gt[p.second]);
    const core::Pose3 p_rel = poses.est[p.first].between(poses.est[p.second]);
    const core::Pose3 e = q_rel.between(p_rel);
    r.stamps.push_back(poses.stamps[p.second]);
    r.translation_errors.push_back(e.translation().norm());
    r.rotation_errors_deg.push_back(core::logQuaternion(e.rotation()).norm() * kRadToDeg);
  }
  r.translation = computeStats(r.translation_errors);
  r.rotation_deg = computeStats(r.rotation_errors_deg);
  return r;
}

}  // namespace omnimapper::eval
