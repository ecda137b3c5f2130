// PlaneRelationsPlugin ("plane_relations"): virtual measurements between
// landmarks (the OmniMapper paper's future work; docs/plugins/plane_relations.md).
//
// A rule plugin: it reads the map's landmarks -- Plane3 variables of
// `plane_symbol` (p0, p1, ... as plane_landmarks declares them, scanned up to
// the first missing index) and Point3 variables of `point_symbol` -- through
// MapperContext::estimate, and proposes landmark-landmark factors when the
// current estimates satisfy a relation within its tolerance:
//   perpendicular  |angle - 90 deg| <= angle_tolerance   PlanePerpendicularFactor
//   parallel       angle or 180 - angle <= angle_tolerance PlaneParallelFactor
//   coplanar       parallel and |d_a - s d_b| <= coplanar_distance
//                  (replaces the parallel factor of that pair) PlaneCoplanarFactor
//   point_on_plane |n . p + d| <= point_distance (nearest plane only)
//                                                        PointOnPlaneFactor
// Each relation type can be switched off; every factor carries the robust
// kernel `robust`, so a relation that the optimised map later contradicts
// (two walls that only looked perpendicular) loses its pull. A pair gets at
// most one factor per relation, proposed once.
//
// The rules run on every `every_n`-th element of the subscribed sensors
// (the elements are only a clock: no raw data is loaded). List the plugin
// after plane_landmarks so it sees the landmarks of the same frame.
// Thread-safety: run-loop thread only.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"

namespace omnimapper::plugins {

struct PlaneRelationsOptions {
  std::vector<std::string> sensors;  ///< sensor ids whose elements trigger the rules
  std::string plane_symbol = "p";
  std::string point_symbol = "l";
  int every_n = 1;  ///< run the rules on every n-th element
  bool perpendicular = true;
  bool parallel = true;
  bool coplanar = true;
  bool point_on_plane = true;
  double angle_tolerance = 5.0 * M_PI / 180.0;  ///< rad
  double coplanar_distance = 0.05;              ///< m
  double point_distance = 0.02;                 ///< m
  double sigma_angle = 1.0 * M_PI / 180.0;      ///< rad, of the normal relations
  double sigma_distance = 0.01;                 ///< m, of offsets and point distances
  /// On every virtual factor: Cauchy, so a wrong relation's pull fades.
  core::RobustKernel robust = *core::RobustKernel::create(core::RobustKernel::Type::kCauchy, 1.0);
  int max_landmarks = 10000;  ///< scan limit per symbol

  core::Status validate() const;
};

/// A relation found between two landmarks (for tests and logs).
struct LandmarkRelation {
  enum class Type { kPerpendicular, kParallel, kCoplanar, kPointOnPlane };
  Type type;
  core::Key a, b;     ///< planes, or (point, plane)
  double sign = 1.0;  ///< parallel / coplanar: b's orientation relative to a's
  bool operator<(const LandmarkRelation& o) const {
    return std::tie(type, a, b) < std::tie(o.type, o.a, o.b);
  }
};

/// The relations the options' rules find between the given planes (n, d) and
/// points, each pair once (a before b in the input order; coplanar pairs are
/// not also reported as parallel).
std::vector<LandmarkRelation> findRelations(
    const std::vector<std::pair<core::Key, Eigen::Vector4d>>& planes,
    const std::vector<std::pair<core::Key, Eigen::Vector3d>>& points,
    const PlaneRelationsOptions& o);

class PlaneRelationsPlugin : public core::MeasurementPluginBase<PlaneRelationsOptions> {
 public:
  static core::Result<std::unique_ptr<PlaneRelationsPlugin>> create(
      std::string name, const PlaneRelationsOptions& options);
  static core::Result<PlaneRelationsOptions> optionsFrom(const core::ParameterMap& params);
  static const core::ParamSchema<PlaneRelationsOptions>& schema();

  bool needsRawData() const override { return false; }
  core::Status start(core::MapperContext& context) override;
  core::Status process(const core::Element& element) override;

  /// Factors added so far, by relation type.
  std::size_t added(LandmarkRelation::Type type) const;

 private:
  PlaneRelationsPlugin(std::string name, const PlaneRelationsOptions& options)
      : MeasurementPluginBase(std::move(name), options) {}
  /// Runs the rules on the current estimates and adds the new factors.
  core::Status propose(const core::Element& element);

  std::set<LandmarkRelation> proposed_;
  std::size_t counter_ = 0;
  std::size_t added_[4] = {0, 0, 0, 0};
};

}  // namespace omnimapper::plugins
