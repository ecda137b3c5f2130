// evaluate(): the whole evaluation of an estimated trajectory against ground
// truth, in the order evo uses: associate by stamp, align the estimate (the
// alignment is applied before both APE and RPE; an SE(3) alignment does not
// change the RPE, a Sim(3) one corrects its scale), then APE, RPE and the KITTI
// drift. toJson() gives the machine-readable result the CLI prints.
#pragma once

#include <cstddef>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/eval/alignment.h"
#include "omnimapper/eval/ape.h"
#include "omnimapper/eval/association.h"
#include "omnimapper/eval/kitti_drift.h"
#include "omnimapper/eval/relation_error.h"
#include "omnimapper/eval/rpe.h"

namespace omnimapper::eval {

struct EvaluationOptions {
  AssociationOptions association;
  AlignmentMode alignment = AlignmentMode::kSE3;
  std::size_t align_first_n = 0;  ///< fit the alignment on the first n pairs; 0: all
  RpeOptions rpe;
  KittiDriftOptions drift;
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

struct EvaluationResult {
  std::size_t gt_poses = 0;
  std::size_t est_poses = 0;
  MatchedPoses matched;  ///< associated poses, the estimate already aligned
  Similarity3 alignment;
  ApeResult ape;
  RpeResult rpe;
  KittiDriftResult drift;
};

/// Fails when the options are invalid, no poses associate, the alignment is
/// degenerate, or the RPE finds no pair.
core::Result<EvaluationResult> evaluate(const core::Trajectory& gt, const core::Trajectory& est,
                                        const EvaluationOptions& options = EvaluationOptions());

/// One line of JSON (json_report.h): {"pairs": n, "gt_poses", "est_poses", "ape": {rmse,
/// mean, median, std, min, max, sse, pairs, "rot_deg": {...}}, "rpe": {... same, pairs =
/// number of pose pairs}, "alignment": {mode, scale, translation [3], rotation [3][3]},
/// "kitti_drift": {t_percent, r_deg_per_100m, segments} or null (too short), "options":
/// {max_diff, delta, delta_unit, all_pairs}}. Translation in metres, rotation in degrees.
/// An error naming the key when a number is not finite.
core::Result<std::string> toJson(const EvaluationResult& result, const EvaluationOptions& options);
/// {"relations": {"used", "missing", translation stats..., "rot_deg": {...}, "squared":
/// {...}, "rot_deg_squared": {...}}}; an error naming the key when a number is not finite.
core::Result<std::string> toJson(const RelationErrorResult& result);

/// A short human-readable table.
std::string formatReport(const EvaluationResult& result, const EvaluationOptions& options);
std::string formatReport(const RelationErrorResult& result);

}  // namespace omnimapper::eval
