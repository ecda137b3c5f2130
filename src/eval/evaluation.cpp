#include "omnimapper/eval/evaluation.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "omnimapper/eval/json_report.h"

namespace omnimapper::eval {

namespace {

// "rmse": .., "mean": .., ... into `out`.
void addStats(JsonDocument& out, const ErrorStats& s) {
  out["rmse"] = s.rmse;
  out["mean"] = s.mean;
  out["median"] = s.median;
  out["std"] = s.std;
  out["min"] = s.min;
  out["max"] = s.max;
  out["sse"] = s.sse;
}

JsonDocument statsJson(const ErrorStats& s) {
  JsonDocument out = JsonDocument::object();
  addStats(out, s);
  return out;
}

JsonDocument metricJson(const ErrorStats& t, const ErrorStats& r, std::size_t pairs) {
  JsonDocument out = statsJson(t);
  out["pairs"] = pairs;
  out["rot_deg"] = statsJson(r);
  return out;
}

std::string statsRow(const char* name, const char* unit, const ErrorStats& s) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "  %-16s %-4s rmse %.6f  mean %.6f  median %.6f  std %.6f  min %.6f  max %.6f\n",
                name, unit, s.rmse, s.mean, s.median, s.std, s.min, s.max);
  return buf;
}

}  // namespace

std::string EvaluationOptions::validate() const {
  if (std::string e = association.validate(); !e.empty()) {
    return "association: " + e;
  }
  if (std::string e = rpe.validate(); !e.empty()) {
    return "rpe: " + e;
  }
  if (drift.step_frames == 0) {
    return "drift: step_frames must be > 0";
  }
  for (double l : drift.lengths) {
    if (!(l > 0.0) || !std::isfinite(l)) {
      return "drift: segment lengths must be > 0";
    }
  }
  return {};
}

core::Result<EvaluationResult> evaluate(const core::Trajectory& gt, const core::Trajectory& est,
                                        const EvaluationOptions& options) {
  if (const std::string err = options.validate(); !err.empty()) {
    return core::Status::Error("evaluation options: " + err);
  }
  EvaluationResult r;
  r.gt_poses = gt.size();
  r.est_poses = est.size();
  const std::vector<AssociatedPair> pairs = associate(gt, est, options.association);
  if (pairs.empty()) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%g s", options.association.max_diff_s);
    return core::Status::Error(
        "no estimated pose has a ground-truth stamp within " + std::string(buf) + " (ground " +
        "truth " + gt.startTime().toString() + " .. " + gt.endTime().toString() + " s, estimate " +
        est.startTime().toString() + " .. " + est.endTime().toString() +
        " s); check the stamps, --max-diff or the time offset");
  }
  r.matched = matchPoses(gt, est, pairs);
  auto alignment =
      computeAlignment(r.matched.gt, r.matched.est, options.alignment, options.align_first_n);
  if (!alignment.ok()) {
    return alignment.status();
  }
  r.alignment = *alignment;
  // An exact identity is not applied: re-building each pose from a rotation matrix would
  // change the last bits, and identical trajectories must give exactly zero error.
  if (!r.alignment.isIdentity()) {
    for (core::Pose3& p : r.matched.est) {
      p = r.alignment.apply(p);
    }
  }
  r.ape = computeApe(r.matched);
  auto rpe = computeRpe(r.matched, options.rpe);
  if (!rpe.ok()) {
    return rpe.status();
  }
  r.rpe = std::move(rpe).value();
  r.drift = computeKittiDrift(r.matched, options.drift);
  return r;
}

core::Result<std::string> toJson(const EvaluationResult& r, const EvaluationOptions& options) {
  JsonDocument o = JsonDocument::object();
  o["pairs"] = r.matched.size();
  o["gt_poses"] = r.gt_poses;
  o["est_poses"] = r.est_poses;
  o["ape"] = metricJson(r.ape.translation, r.ape.rotation_deg, r.matched.size());
  o["rpe"] = metricJson(r.rpe.translation, r.rpe.rotation_deg, r.rpe.pairs.size());
  const Eigen::Matrix3d& R = r.alignment.rotation;
  const Eigen::Vector3d& t = r.alignment.translation;
  JsonDocument& alignment = o["alignment"];
  alignment["mode"] = alignmentModeName(options.alignment);
  alignment["scale"] = r.alignment.scale;
  alignment["translation"] = JsonDocument::array({t.x(), t.y(), t.z()});
  alignment["rotation"] = JsonDocument::array();
  for (int i = 0; i < 3; ++i) alignment["rotation"].push_back(JsonDocument::array({R(i, 0), R(i, 1), R(i, 2)}));
  if (r.drift.segments.empty()) {
    o["kitti_drift"] = nullptr;  // shorter than every segment length: no drift, not an error
  } else {
    o["kitti_drift"] = {{"t_percent", r.drift.translation_percent},
                        {"r_deg_per_100m", r.drift.rotation_deg_per_100m},
                        {"segments", r.drift.segments.size()}};
  }
  o["options"] = {{"max_diff", options.association.max_diff_s},
                  {"delta", options.rpe.delta},
                  {"delta_unit", deltaUnitName(options.rpe.unit)},
                  {"all_pairs", options.rpe.all_pairs}};
  return dumpJsonReport(o);
}

core::Result<std::string> toJson(const RelationErrorResult& r) {
  JsonDocument rel = JsonDocument::object();
  rel["used"] = r.used;
  rel["missing"] = r.missing;
  addStats(rel, r.translation);
  rel["rot_deg"] = statsJson(r.rotation_deg);
  rel["squared"] = statsJson(r.translation_squared);
  rel["rot_deg_squared"] = statsJson(r.rotation_deg_squared);
  JsonDocument o = JsonDocument::object();
  o["relations"] = std::move(rel);
  return dumpJsonReport(o);
}

std::string formatReport(const EvaluationResult& r, const EvaluationOptions& options) {
  std::string o;
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "associated %zu of %zu ground-truth / %zu estimated poses (max diff %g s)\n",
                r.matched.size(), r.gt_poses, r.est_poses, options.association.max_diff_s);
  o += buf;
  std::snprintf(buf, sizeof(buf), "alignment %s, scale %.6f\n",
                alignmentModeName(options.alignment), r.alignment.scale);
  o += buf;
  o += "APE\n";
  o += statsRow("translation", "m", r.ape.translation);
  o += statsRow("rotation", "deg", r.ape.rotation_deg);
  std::snprintf(buf, sizeof(buf), "RPE (delta %g %s, %s, %zu pairs)\n", options.rpe.delta,
                deltaUnitName(options.rpe.unit),
                options.rpe.all_pairs ? "all pairs" : "consecutive pairs", r.rpe.pairs.size());
  o += buf;
  o += statsRow("translation", "m", r.rpe.translation);
  o += statsRow("rotation", "deg", r.rpe.rotation_deg);
  if (!r.drift.segments.empty()) {
    std::snprintf(buf, sizeof(buf),
                  "KITTI drift: translation %.4f %%, rotation %.4f deg/100m (%zu segments)\n",
                  r.drift.translation_percent, r.drift.rotation_deg_per_100m,
                  r.drift.segments.size());
    o += buf;
  }
  return o;
}

std::string formatReport(const RelationErrorResult& r) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "relations: %zu used, %zu without poses\n", r.used, r.missing);
  std::string o = buf;
  o += statsRow("translation", "m", r.translation);
  o += statsRow("rotation", "deg", r.rotation_deg);
  // The layout of the tables of Kuemmerle et al. 2009 (and cartographer's
  // comparison): mean +- std of the absolute and of the squared errors.
  o += "published format (Kuemmerle et al. 2009, mean +- std)\n";
  std::snprintf(buf, sizeof(buf), "  translation  abs %.4f +- %.4f m   squared %.4f +- %.4f m^2\n",
                r.translation.mean, r.translation.std, r.translation_squared.mean,
                r.translation_squared.std);
  o += buf;
  std::snprintf(buf, sizeof(buf),
                "  rotation     abs %.3f +- %.3f deg   squared %.3f +- %.3f deg^2\n",
                r.rotation_deg.mean, r.rotation_deg.std, r.rotation_deg_squared.mean,
                r.rotation_deg_squared.std);
  o += buf;
  return o;
}

}  // namespace omnimapper::eval
