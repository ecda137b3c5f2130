#include "omnimapper/plugins/plane_relations.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/graph/plane_factors.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

constexpr core::EnumName<LandmarkRelation::Type> kRelationNames[] = {
    {LandmarkRelation::Type::kPerpendicular, "perpendicular"},
    {LandmarkRelation::Type::kParallel, "parallel"},
    {LandmarkRelation::Type::kCoplanar, "coplanar"},
    {LandmarkRelation::Type::kPointOnPlane, "point_on_plane"}};

}  // namespace

Status PlaneRelationsOptions::validate() const {
  if (sensors.empty()) return Status::Error("plane_relations: no sensor given (sensors)");
  if (Status s = PlaneRelationsPlugin::schema().check(*this); !s) return s;
  for (const std::string* sym : {&plane_symbol, &point_symbol}) {
    if (sym->size() != 1 || *sym == "x")
      return Status::Error("plane_relations: a symbol must be one letter other than 'x', not '" +
                           *sym + "'");
  }
  if (plane_symbol == point_symbol)
    return Status::Error("plane_relations: plane_symbol and point_symbol must differ");
  return Status::Ok();
}

// The rules of the header, on unit normals: angle = acos(n_a . n_b).
std::vector<LandmarkRelation> findRelations(
    const std::vector<std::pair<core::Key, Eigen::Vector4d>>& planes,
    const std::vector<std::pair<core::Key, Eigen::Vector3d>>& points,
    const PlaneRelationsOptions& o) {
  using T = LandmarkRelation::Type;
  std::vector<LandmarkRelation> out;
  const double sin_tol = std::sin(o.angle_tolerance), cos_tol = std::cos(o.angle_tolerance);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d na = planes[i].second.head<3>().normalized();
    const double da = planes[i].second(3) / planes[i].second.head<3>().norm();
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const Eigen::Vector3d nb = planes[j].second.head<3>().normalized();
      const double db = planes[j].second(3) / planes[j].second.head<3>().norm();
      const double c = na.dot(nb);
      if (o.perpendicular && std::abs(c) <= sin_tol) {
        out.push_back({T::kPerpendicular, planes[i].first, planes[j].first, 1.0});
        continue;
      }
      if (std::abs(c) < cos_tol) continue;
      const double s = c >= 0.0 ? 1.0 : -1.0;
      if (o.coplanar && std::abs(da - s * db) <= o.coplanar_distance) {
        out.push_back({T::kCoplanar, planes[i].first, planes[j].first, s});
      } else if (o.parallel) {
        out.push_back({T::kParallel, planes[i].first, planes[j].first, s});
      }
    }
  }
  if (o.point_on_plane) {
    for (const auto& [pk, p] : points) {
      double best = std::numeric_limits<double>::infinity();
      std::optional<core::Key> plane;
      for (const auto& [lk, l] : planes) {
        const double dist = std::abs(l.head<3>().dot(p) + l(3)) / l.head<3>().norm();
        if (dist < best) {
          best = dist;
          plane = lk;
        }
      }
      if (plane && best <= o.point_distance) out.push_back({T::kPointOnPlane, pk, *plane, 1.0});
    }
  }
  return out;
}

Result<std::unique_ptr<PlaneRelationsPlugin>> PlaneRelationsPlugin::create(
    std::string name, const PlaneRelationsOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<PlaneRelationsPlugin>(new PlaneRelationsPlugin(std::move(name), options));
}

Status PlaneRelationsPlugin::start(core::MapperContext& context) {
  return startIn(3, "plane_relations", context);
}

std::size_t PlaneRelationsPlugin::added(LandmarkRelation::Type type) const {
  return added_[static_cast<int>(type)];
}

Status PlaneRelationsPlugin::process(const core::Element& e) {
  if (context_ == nullptr) return Status::Error("plane_relations: process() before start()");
  if (counter_++ % static_cast<std::size_t>(options_.every_n) != 0) return Status::Ok();
  return propose(e);
}

Status PlaneRelationsPlugin::propose(const core::Element& e) {
  std::vector<std::pair<core::Key, Eigen::Vector4d>> planes;
  std::vector<std::pair<core::Key, Eigen::Vector3d>> points;
  for (int i = 0; i < options_.max_landmarks; ++i) {
    const auto v = context_->estimate(core::Key(options_.plane_symbol[0], i));
    if (!v) break;
    if (v->type() == core::VariableType::plane3())
      planes.emplace_back(core::Key(options_.plane_symbol[0], i), v->plane3());
  }
  for (int i = 0; i < options_.max_landmarks && options_.point_on_plane; ++i) {
    const auto v = context_->estimate(core::Key(options_.point_symbol[0], i));
    if (!v) break;
    if (v->type() == core::VariableType::point3())
      points.emplace_back(core::Key(options_.point_symbol[0], i), v->point3());
  }
  const double sa = options_.sigma_angle, sd = options_.sigma_distance;
  for (const LandmarkRelation& r : findRelations(planes, points, options_)) {
    if (!proposed_.insert(r).second) continue;
    // A coplanar pair proposed as parallel before keeps its parallel factor
    // and gets the offset through the coplanar one: the normal part counts
    // twice, which the robust kernel and the small sigma make harmless.
    Result<core::NoiseModel> noise = core::Status::Error("unset");
    core::FactorPtr factor;
    using T = LandmarkRelation::Type;
    switch (r.type) {
      case T::kPerpendicular:
        noise = core::NoiseModel::isotropic(1, sa);
        if (noise.ok())
          factor =
              std::make_shared<core::PlanePerpendicularFactor>(r.a, r.b, *noise, options_.robust);
        break;
      case T::kParallel:
        noise = core::NoiseModel::isotropic(3, sa);
        if (noise.ok())
          factor = std::make_shared<core::PlaneParallelFactor>(r.a, r.b, r.sign, *noise,
                                                               options_.robust);
        break;
      case T::kCoplanar: {
        Eigen::Vector4d sig(sa, sa, sa, sd);
        noise = core::NoiseModel::fromSigmas(sig);
        if (noise.ok())
          factor = std::make_shared<core::PlaneCoplanarFactor>(r.a, r.b, r.sign, *noise,
                                                               options_.robust);
        break;
      }
      case T::kPointOnPlane:
        noise = core::NoiseModel::isotropic(1, sd);
        if (noise.ok())
          factor = std::make_shared<core::PointOnPlaneFactor>(r.a, r.b, *noise, options_.robust);
        break;
    }
    if (!noise.ok()) return Status::Error("plane_relations '" + name_ + "': " + noise.error());
    core::FactorMetadata meta;
    meta.plugin = name_;
    meta.time = core::TimeRange::at(e.stamp);
    if (Status s = context_->addFactor(std::move(factor), meta); !s) {
      return Status::Error("plane_relations '" + name_ +
                           "': " + core::enumName(kRelationNames, r.type) + " " + r.a.toString() +
                           "-" + r.b.toString() + ": " + s.message());
    }
    ++added_[static_cast<int>(r.type)];
  }
  return Status::Ok();
}

const core::ParamSchema<PlaneRelationsOptions>& PlaneRelationsPlugin::schema() {
  using O = PlaneRelationsOptions;
  using R = core::ParamRange;
  return detail::schemaOnce<O>("plane_relations", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors,
            "sensor ids whose elements run the rules (reserved: set from `sensors`)");
    s.text("plane_symbol", &O::plane_symbol, "key symbol of the plane landmarks");
    s.text("point_symbol", &O::point_symbol, "key symbol of the point landmarks");
    s.integer("every_n", &O::every_n, 1, 1'000'000, "run the rules on every n-th element");
    s.flag("perpendicular", &O::perpendicular, "propose plane-plane perpendicular factors");
    s.flag("parallel", &O::parallel, "propose plane-plane parallel factors");
    s.flag("coplanar", &O::coplanar, "propose plane-plane coplanar factors");
    s.flag("point_on_plane", &O::point_on_plane, "propose point-on-plane factors");
    s.angleDeg("angle_tolerance_deg", &O::angle_tolerance, R::openLow(0.0, 45.0),
               "a relation holds within this angle (90 deg or 0/180 deg)");
    s.real("coplanar_distance", &O::coplanar_distance, R::openLow(0.0, 10.0), "m",
           "parallel planes this close in offset are coplanar");
    s.real("point_distance", &O::point_distance, R::openLow(0.0, 10.0), "m",
           "a point this close to its nearest plane lies on it");
    s.angleDeg("sigma_angle_deg", &O::sigma_angle, R::openLow(0.0, 90.0),
               "sigma of the normal relations");
    s.real("sigma_distance", &O::sigma_distance, R::openLow(0.0, 10.0), "m",
           "sigma of the coplanar offset and the point distance");
    s.custom("robust", detail::robustKernelParam(&O::robust),
             "robust kernel of every virtual factor");
    s.integer("max_landmarks", &O::max_landmarks, 1, 100'000'000,
              "landmark indices scanned per symbol");
  });
}

Result<PlaneRelationsOptions> PlaneRelationsPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(schema(), p);
}

}  // namespace omnimapper::plugins
