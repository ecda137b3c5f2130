#include "omnimapper/eval/relation_error.h"

#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "omnimapper/core/math/so3.h"
#include "omnimapper/eval/association.h"

namespace omnimapper::eval {

namespace {

constexpr double kRadToDeg = 57.295779513082320876798;  // 180 / pi

bool parseFinite(const std::string& token, double* out) {
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size() || !std::isfinite(v)) {
    return false;
  }
  *out = v;
  return true;
}

std::optional<core::Pose3> poseAt(const core::Trajectory& traj, core::Timestamp t_relation,
                                  const RelationErrorOptions& options) {
  // The trajectory's stamp s stands for s + offset, so the relation's t is s = t - offset.
  const core::Timestamp t = core::Timestamp::fromNanoseconds(
      t_relation.nanoseconds() - static_cast<std::int64_t>(std::llround(options.offset_s * 1e9)));
  if (options.interpolate) {
    // Outside the trajectory's time span this falls back to the nearest pose below.
    if (auto p = traj.interpolate(t)) {
      return p;
    }
  }
  const auto max_diff = static_cast<std::int64_t>(std::llround(options.max_diff_s * 1e9));
  if (auto i = traj.nearest(t, max_diff)) {
    return traj.pose(*i);
  }
  return std::nullopt;
}

}  // namespace

// The stamp lookup takes the same two settings, with the same rules, as
// trajectory association.
std::string RelationErrorOptions::validate() const {
  AssociationOptions stamps;
  stamps.max_diff_s = max_diff_s;
  stamps.offset_s = offset_s;
  return stamps.validate();
}

core::Result<std::vector<Relation>> parseRelations(const std::string& text,
                                                   const std::string& name) {
  static const char* const kNames[] = {"t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"};
  std::vector<Relation> out;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string tok; fields >> tok;) {
      f.push_back(tok);
    }
    if (f.empty() || f.front().front() == '#') {
      continue;
    }
    const std::string at = name + ":" + std::to_string(number) + ": ";
    if (f.size() != 8) {
      return core::Status::Error(at +
                                 "a relation expects 8 numbers (t1 t2 x y z roll pitch "
                                 "yaw), found " +
                                 std::to_string(f.size()) + " fields");
    }
    double v[8];
    for (int k = 0; k < 8; ++k) {
      if (!parseFinite(f[static_cast<std::size_t>(k)], &v[k])) {
        return core::Status::Error(at + kNames[k] + " is '" + f[static_cast<std::size_t>(k)] +
                                   "', expected a finite number");
      }
    }
    // R = Rz(yaw) Ry(pitch) Rx(roll), the convention of the published relation files.
    const Eigen::Quaterniond q = Eigen::AngleAxisd(v[7], Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(v[6], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitX());
    Relation r;
    r.t1 = core::Timestamp::fromSeconds(v[0]);
    r.t2 = core::Timestamp::fromSeconds(v[1]);
    r.T_1_2 = core::Pose3(q, Eigen::Vector3d(v[2], v[3], v[4]));
    r.line = number;
    out.push_back(r);
  }
  if (out.empty()) {
    return core::Status::Error(name + ": no relations");
  }
  return out;
}

core::Result<std::vector<Relation>> readRelations(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return core::Status::Error("cannot read '" + path.string() + "': " + std::strerror(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseRelations(ss.str(), path.string());
}

core::Result<RelationErrorResult> computeRelationError(const core::Trajectory& trajectory,
                                                       const std::vector<Relation>& relations,
                                                       const RelationErrorOptions& options) {
  if (const std::string err = options.validate(); !err.empty()) {
    return core::Status::Error("relation error: " + err);
  }
  RelationErrorResult r;
  std::vector<double> t_sq, r_sq;
  for (const Relation& rel : relations) {
    const auto a = poseAt(trajectory, rel.t1, options);
    const auto b = poseAt(trajectory, rel.t2, options);
    if (!a || !b) {
      if (options.fail_on_missing) {
        return core::Status::Error("relation on line " + std::to_string(rel.line) +
                                   ": the trajectory has no pose at " +
                                   (!a ? rel.t1 : rel.t2).toString() + " s");
      }
      ++r.missing;
      continue;
    }
    // Kümmerle et al. 2009: the error is delta (-) delta* = delta*^-1 delta.
    const core::Pose3 delta = a->between(*b);
    const core::Pose3 e = rel.T_1_2.between(delta);
    const double te = e.translation().norm();
    const double re = core::logQuaternion(e.rotation()).norm() * kRadToDeg;
    r.stamps.push_back(rel.t2);
    r.translation_errors.push_back(te);
    r.rotation_errors_deg.push_back(re);
    t_sq.push_back(te * te);
    r_sq.push_back(re * re);
  }
  r.used = r.translation_errors.size();
  if (r.used == 0) {
    return core::Status::Error("relation error: none of the " + std::to_string(relations.size()) +
                               " relations has poses in the trajectory (check the stamps or the time offset)");
  }
  r.translation = computeStats(r.translation_errors);
  r.rotation_deg = computeStats(r.rotation_errors_deg);
  r.translation_squared = computeStats(t_sq);
  r.rotation_deg_squared = computeStats(r_sq);
  return r;
}

}  // namespace omnimapper::eval
