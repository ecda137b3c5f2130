#include "omnimapper/plugins/landmarks_output.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <set>

#include "omnimapper/io/atomic_file.h"
#include "omnimapper/plugins/plane_fit.h"
#include "omnimapper/plugins/plane_landmarks.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

// Shortest round-trip text of a double (JSON has no NaN: those become null).
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

std::string vec(const Eigen::Vector3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

// JSON string of a key ("p0"); key names are letters and digits only.
std::string keyText(core::Key k) { return "\"" + k.toString() + "\""; }

}  // namespace

// The boundaries are rebuilt from the observations at the optimised poses,
// not kept from the time of association, so the file agrees with the
// trajectory the same snapshot writes.
std::vector<PlaneMapEntry> buildPlaneMap(const core::MapSnapshot& snapshot, int min_observations) {
  struct Acc {
    std::vector<Eigen::Vector3d> points;
    std::set<core::Key> poses;
    std::size_t measurements = 0;
  };
  std::map<core::Key, Acc> acc;
  for (const core::AttachedData& a : *snapshot.attached) {
    const auto* obs = dynamic_cast<const PlaneObservations*>(a.data.get());
    if (obs == nullptr) continue;
    const core::Variable* pose = snapshot.estimates.find(a.pose);
    if (pose == nullptr) continue;  // marginalised without a retained estimate
    const core::Pose3 T_world_base = core::poseAsPose3(*pose);
    for (const PlaneObservations::Observation& o : obs->observations) {
      Acc& entry = acc[o.landmark];
      entry.poses.insert(a.pose);
      ++entry.measurements;
      for (const Eigen::Vector3d& p : o.plane_base.hull) entry.points.push_back(T_world_base * p);
    }
  }
  std::vector<PlaneMapEntry> out;
  for (const auto& [key, value] : snapshot.estimates) {
    if (value.type() != core::VariableType::plane3()) continue;
    PlaneMapEntry e;
    e.key = key;
    e.plane = value.plane3();
    if (auto it = acc.find(key); it != acc.end()) {
      e.observations = it->second.poses.size();
      e.measurements = it->second.measurements;
      const std::vector<Eigen::Vector2d> hull2 =
          convexHull2d(projectToPlane(it->second.points, e.plane));
      e.area = polygonArea(hull2);
      e.hull = liftFromPlane(hull2, e.plane);
    }
    if (static_cast<int>(e.observations) < min_observations) continue;
    out.push_back(std::move(e));
  }
  return out;
}

std::string landmarksJson(const core::MapSnapshot& snapshot, int min_observations) {
  std::string s = "{\"format\": \"omnimapper landmarks\", \"version\": 1, \"frame\": \"world\",\n";
  s += " \"planes\": [";
  bool first = true;
  for (const PlaneMapEntry& e : buildPlaneMap(snapshot, min_observations)) {
    s += first ? "\n" : ",\n";
    first = false;
    s += "  {\"key\": " + keyText(e.key) + ", \"normal\": " + vec(e.plane.head<3>()) +
         ", \"d\": " + num(e.plane(3)) + ", \"observations\": " + std::to_string(e.observations) +
         ", \"measurements\": " + std::to_string(e.measurements) + ", \"area_m2\": " + num(e.area) +
         ", \"hull\": [";
    for (std::size_t i = 0; i < e.hull.size(); ++i) s += (i ? ", " : "") + vec(e.hull[i]);
    s += "]}";
  }
  s += "],\n \"points\": [";
  first = true;
  for (const auto& [key, value] : snapshot.estimates) {
    if (value.type() != core::VariableType::point3()) continue;
    s += first ? "\n" : ",\n";
    first = false;
    s += "  {\"key\": " + keyText(key) + ", \"position\": " + vec(value.point3()) + "}";
  }
  s += "]}\n";
  return s;
}

const core::ParamSchema<LandmarksOutputOptions>& LandmarksOutput::schema() {
  using O = LandmarksOutputOptions;
  return detail::schemaOnce<O>("landmarks", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.integer("min_observations", &O::min_observations, 1, 1'000'000,
              "planes seen from fewer poses are left out");
  });
}

Result<LandmarksOutputOptions> LandmarksOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

Status LandmarksOutput::write(const core::MapSnapshot& snapshot) {
  return io::writeFileAtomic(options_.output_dir / (options_.basename + ".json"),
                             landmarksJson(snapshot, options_.min_observations));
}

}  // namespace omnimapper::plugins
