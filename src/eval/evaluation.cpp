#include "omnimapper/eval/evaluation.h"

#include <cmath>
#include <cstdio>

namespace omnimapper::eval {

namespace {

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) {
    return "null";
  }
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// "rmse": .., "mean": .., ... without braces.
std::string statsFields(const ErrorStats& s) {
  return "\"rmse\": " + jsonNumber(s.rmse) + ", \"mean\": " + jsonNumber(s.mean) +
         ", \"median\": " + jsonNumber(s.median) + ", \"std\": " + jsonNumber(s.std) +
         ", \"min\": " + jsonNumber(s.min) + ", \"max\": " + jsonNumber(s.max) +
         ", \"sse\": " + jsonNumber(s.sse);
}

std::string metricJson(const ErrorStats& t, const ErrorStats& r, std::size_t pairs) {
  return "{" + statsFields(t) + ", \"pairs\": " + std::to_string(pairs) + ", \"rot_deg\": {" +
         statsFields(r) + "}}";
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

std::string toJson(const EvaluationResult& r, const EvaluationOptions& options) {
  std::string o = "{";
  o += "\"pairs\": " + std::to_string(r.matched.size());
  o += ", \"gt_poses\": " + std::to_string(r.gt_poses);
  o += ", \"est_poses\": " + std::to_string(r.est_poses);
  o += ", \"ape\": " + metricJson(r.ape.translation, r.ape.rotation_deg, r.matched.size());
  o += ", \"rpe\": " + metricJson(r.rpe.translation, r.rpe.rotation_deg, r.rpe.pairs.size());
  const Eigen::Matrix3d& R = r.alignment.rotation;
  o += ", \"alignment\": {\"mode\": " + jsonString(alignmentModeName(options.alignment)) +
       ", \"scale\": " + jsonNumber(r.alignment.scale) + ", \"translation\": [" +
       jsonNumber(r.alignment.translation.x()) + ", " + jsonNumber(r.alignment.translation.y()) +
       ", " + jsonNumber(r.alignment.translation.z()) + "], \"rotation\": [";
  for (int i = 0; i < 3; ++i) {
    o += std::string(i ? ", " : "") + "[" + jsonNumber(R(i, 0)) + ", " + jsonNumber(R(i, 1)) +
         ", " + jsonNumber(R(i, 2)) + "]";
  }
  o += "]}";
  if (r.drift.segments.empty()) {
    o += ", \"kitti_drift\": null";
  } else {
    o += ", \"kitti_drift\": {\"t_percent\": " + jsonNumber(r.drift.translation_percent) +
         ", \"r_deg_per_100m\": " + jsonNumber(r.drift.rotation_deg_per_100m) +
         ", \"segments\": " + std::to_string(r.drift.segments.size()) + "}";
  }
  char delta[32];
  std::snprintf(delta, sizeof(delta), "%.17g", options.rpe.delta);
  o += ", \"options\": {\"max_diff\": " + jsonNumber(options.association.max_diff_s) +
       ", \"delta\": " + delta +
       ", \"delta_unit\": " + jsonString(deltaUnitName(options.rpe.unit)) +
       ", \"all_pairs\": " + (options.rpe.all_pairs ? "true" : "false") + "}";
  o += "}";
  return o;
}

std::string toJson(const RelationErrorResult& r) {
  return "{\"relations\": {\"used\": " + std::to_string(r.used) +
         ", \"missing\": " + std::to_string(r.missing) + ", " + statsFields(r.translation) +
         ", \"rot_deg\": {" + statsFields(r.rotation_deg) + "}, \"squared\": {" +
         statsFields(r.translation_squared) + "}, \"rot_deg_squared\": {" +
         statsFields(r.rotation_deg_squared) + "}}}";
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
  return o;
}

}  // namespace omnimapper::eval
