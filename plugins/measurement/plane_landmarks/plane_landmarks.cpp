#include "omnimapper/plugins/plane_landmarks.h"

#include <cmath>
#include <limits>

#include "omnimapper/core/graph/plane_factors.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/plugins/landmarks_output.h"
#include "omnimapper/plugins/plane_relations.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"

namespace omnimapper::plugins {

using core::Pose3;

std::size_t PlaneObservations::byteSize() const {
  std::size_t n = sizeof(*this) + observations.capacity() * sizeof(Observation);
  for (const Observation& o : observations)
    n += o.plane_base.hull.capacity() * sizeof(Eigen::Vector3d);
  return n;
}

Status PlaneLandmarksOptions::validate() const {
  if (sensors.empty()) return Status::Error("plane_landmarks: no sensor given (sensors)");
  if (Status s = PlaneLandmarksPlugin::schema().check(*this); !s) return s;
  if (!(extraction.max_depth > extraction.min_depth))
    return Status::Error("plane_landmarks: need 0 < min_depth < max_depth");
  if (symbol.size() != 1 || symbol == "x")
    return Status::Error("plane_landmarks: symbol must be one letter other than 'x', not '" +
                         symbol + "'");
  return Status::Ok();
}

Result<std::unique_ptr<PlaneLandmarksPlugin>> PlaneLandmarksPlugin::create(
    std::string name, const PlaneLandmarksOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<PlaneLandmarksPlugin>(new PlaneLandmarksPlugin(std::move(name), options));
}

Status PlaneLandmarksPlugin::start(core::MapperContext& context) {
  return startIn(3, "plane_landmarks", context);
}

Result<std::vector<PlaneFit>> PlaneLandmarksPlugin::planesOf(const core::Element& e) const {
  const auto& x = options_.extraction;
  if (const auto* frame = dynamic_cast<const core::RgbdFrame*>(e.raw.get())) {
    if (frame->cloud) return extractPlanes(*frame->cloud, x);
    auto cloud =
        backProjectDepth(frame->depth, frame->intrinsics, x.stride, x.min_depth, x.max_depth);
    if (!cloud.ok()) return cloud.status();
    return extractPlanes(*cloud, x);
  }
  if (const auto* cloud = dynamic_cast<const core::PointCloud*>(e.raw.get())) {
    // A cloud read from a file: keep only the configured depth range too.
    core::PointCloud copy = *cloud;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (Eigen::Vector3f& p : copy.points) {
      const double r = p.norm();
      if (!(r >= x.min_depth && r <= x.max_depth)) p.setConstant(nan);
    }
    return extractPlanes(copy, x);
  }
  return Status::Error("expected an RGB-D frame or a point cloud");
}

// Trevor et al. 2012, sec. III: extract, move to the map frame at the
// current pose estimate, associate (or create), add a pose-plane factor.
Status PlaneLandmarksPlugin::process(const core::Element& e) {
  if (context_ == nullptr) return Status::Error("plane_landmarks: process() before start()");
  const std::string who = "plane_landmarks '" + name_ + "': element " + detail::locationOf(e);
  if (!e.raw) return Status::Error(who + ": no raw data");
  std::optional<core::Key> pose_key;
  if (options_.keyframes_only) {
    pose_key = context_->findSymbolAtTime(e.stamp);
    if (!pose_key) return Status::Ok();  // not a keyframe of the odometry
  }
  auto planes = planesOf(e);
  if (!planes.ok()) return Status::Error(who + ": " + planes.error());
  if (planes->empty()) return Status::Ok();

  Pose3 T_base_sensor;
  if (context_->sensorFrames().contains(e.sensor)) {
    auto T = context_->sensorFrames().T_base_sensor3(e.sensor, e.stamp);
    if (!T.ok()) return Status::Error(who + ": " + T.error());
    T_base_sensor = *T;
  }
  if (!pose_key) pose_key = context_->getSymbolAtTime(e.stamp);
  const std::optional<core::Variable> pose = context_->estimate(*pose_key);
  if (!pose || pose->type() != core::VariableType::pose3())
    return Status::Error(who + ": no Pose3 estimate for " + pose_key->toString());
  const Pose3 T_world_base = pose->pose3();

  // The landmarks' latest estimates (the optimiser moves them between frames).
  for (PlaneLandmark& l : landmarks_) {
    if (auto v = context_->estimate(l.key); v && v->type() == core::VariableType::plane3())
      l.plane = v->plane3();
  }

  auto attached = std::make_shared<PlaneObservations>();
  for (const PlaneFit& fit_sensor : *planes) {
    PlaneFit in_base = transformPlane(T_base_sensor, fit_sensor);
    const PlaneFit in_world = transformPlane(T_world_base, in_base);
    std::optional<std::size_t> index = associatePlane(in_world, landmarks_, options_.association);
    if (!index) {
      auto key = context_->allocateKey(options_.symbol[0]);
      if (!key.ok()) return Status::Error(who + ": " + key.error());
      core::Variable initial = core::Variable::fromPlane3(in_world.normal, in_world.d);
      if (Status s = context_->addVariable(*key, initial, e.stamp); !s)
        return Status::Error(who + ": " + s.message());
      PlaneLandmark l;
      l.key = *key;
      l.plane = initial.plane3();
      l.hull = in_world.hull;
      landmarks_.push_back(std::move(l));
      index = landmarks_.size() - 1;
    }
    PlaneLandmark& l = landmarks_[*index];
    // Orient the measurement like the landmark seen from this pose (the
    // factor's error compares oriented normals; association already gated
    // the angle, so this flips only a landmark seen edge-on before).
    const Eigen::Vector3d predicted = T_world_base.rotationMatrix().transpose() * l.plane.head<3>();
    if (predicted.dot(in_base.normal) < 0.0) in_base = flipPlane(in_base);
    auto noise = core::NoiseModel::fromCovariance(planeCovariance(in_base, options_.noise));
    if (!noise.ok()) return Status::Error(who + ": " + noise.error());
    core::FactorMetadata meta;
    meta.plugin = name_;
    meta.time = core::TimeRange::at(e.stamp);
    meta.source_elements = {e.id};
    meta.measurement = Eigen::VectorXd(in_base.coefficients());
    if (Status s = context_->addFactor(
            std::make_shared<core::PosePlaneFactor>(*pose_key, l.key, in_base.coefficients(),
                                                    *noise, options_.robust),
            meta);
        !s) {
      return Status::Error(who + ": " + s.message());
    }
    l.hull = mergeHulls(l.hull, in_world.hull, l.plane);
    ++l.observations;
    ++observations_;
    attached->observations.push_back({l.key, std::move(in_base)});
  }
  ++frames_used_;
  if (Status s = context_->attachSensorData(*pose_key, name_, std::move(attached)); !s)
    return Status::Error(who + ": " + s.message());
  return Status::Ok();
}

const core::ParamSchema<PlaneLandmarksOptions>& PlaneLandmarksPlugin::schema() {
  using O = PlaneLandmarksOptions;
  using R = core::ParamRange;
  return detail::schemaOnce<O>("plane_landmarks", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors,
            "RGB-D or point-cloud sensor ids (reserved: set from `sensors`)");
    // Extraction.
    s.integer(
        "stride", [](O& o) -> int& { return o.extraction.stride; }, 1, 64,
        "pixel step of the back-projected depth image");
    s.real(
        "min_depth", [](O& o) -> double& { return o.extraction.min_depth; }, R::atLeast(0.0), "m",
        "nearer points are ignored");
    s.real(
        "max_depth", [](O& o) -> double& { return o.extraction.max_depth; }, R::above(0.0), "m",
        "farther points are ignored; > `min_depth`");
    s.integer(
        "min_inliers", [](O& o) -> int& { return o.extraction.min_inliers; }, 3, 100'000'000,
        "points of the smallest plane (of the strided cloud)");
    s.integer(
        "max_planes", [](O& o) -> int& { return o.extraction.max_planes; }, 1, 1000,
        "largest planes kept per frame");
    s.real(
        "max_rms", [](O& o) -> double& { return o.extraction.max_rms; }, R::openLow(0.0, 1.0), "m",
        "segments farther from their fitted plane (RMS) are not planes");
    s.real(
        "trim_sigmas", [](O& o) -> double& { return o.extraction.trim_sigmas; },
        R::closed(0.0, 100.0), "",
        "refit drops points beyond this many robust sigmas (>= 1 mm) and refits; 0: off");
    s.angleDeg(
        "angular_threshold_deg", [](O& o) -> double& { return o.extraction.angular_threshold; },
        R::openLow(0.0, 90.0), "organised segmentation: normal angle joining a region");
    s.real(
        "distance_threshold", [](O& o) -> double& { return o.extraction.distance_threshold; },
        R::openLow(0.0, 1.0), "m at 1 m",
        "organised segmentation: plane distance joining a region (PCL scales it with depth)");
    s.real(
        "max_curvature", [](O& o) -> double& { return o.extraction.max_curvature; },
        R::openLow(0.0, 1.0), "", "organised segmentation: surface variation of a region point");
    s.real(
        "normal_smoothing", [](O& o) -> double& { return o.extraction.normal_smoothing; },
        R::openLow(0.0, 100.0), "px", "integral-image normal window");
    s.real(
        "max_depth_change", [](O& o) -> double& { return o.extraction.max_depth_change; },
        R::openLow(0.0, 1.0), "fraction", "depth jump that ends a normal's window");
    s.real(
        "ransac_distance", [](O& o) -> double& { return o.extraction.ransac_distance; },
        R::openLow(0.0, 1.0), "m", "unorganised clouds: RANSAC inlier distance");
    s.integer(
        "ransac_iterations", [](O& o) -> int& { return o.extraction.ransac_iterations; }, 1,
        1'000'000, "unorganised clouds: RANSAC iterations per plane");
    // Association.
    s.angleDeg(
        "max_angle_deg", [](O& o) -> double& { return o.association.max_angle; },
        R::openLow(0.0, 90.0), "association: normal angle to a landmark");
    s.real(
        "max_distance", [](O& o) -> double& { return o.association.max_distance; },
        R::openLow(0.0, 10.0), "m", "association: centroid distance from a landmark's plane");
    s.real(
        "min_overlap", [](O& o) -> double& { return o.association.min_overlap; },
        R::closed(0.0, 1.0), "fraction",
        "association: hull overlap over the smaller hull; 0: not tested");
    // Noise.
    s.real(
        "point_sigma", [](O& o) -> double& { return o.noise.point_sigma; }, R::openLow(0.0, 1.0),
        "m", "smallest per-point noise along the normal");
    s.angleDeg(
        "min_sigma_angle_deg", [](O& o) -> double& { return o.noise.min_sigma_angle; },
        R::closed(0.0, 90.0), "added in quadrature to each normal axis");
    s.real(
        "min_sigma_distance", [](O& o) -> double& { return o.noise.min_sigma_distance; },
        R::closed(0.0, 10.0), "m", "added in quadrature to the plane offset");
    s.custom("robust", detail::robustKernelParam(&O::robust),
             "robust kernel of the pose-plane factors");
    s.text("symbol", &O::symbol, "key symbol of the plane landmarks (one letter, not x)");
    s.flag("keyframes_only", &O::keyframes_only,
           "observe only at poses an earlier plugin made (e.g. rgbd_odometry keyframes)");
  });
}

Result<PlaneLandmarksOptions> PlaneLandmarksPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(
      schema(), p, [](const PlaneLandmarksOptions& o, const core::ParameterMap& p) {
        if (o.extraction.max_depth > o.extraction.min_depth) return Status::Ok();
        return Status::Error(p.describeKey("max_depth") + ": must exceed min_depth");
      });
}

Status registerPlaneLandmarksPlugins(core::PluginRegistry& registry) {
  if (Status s = detail::registerMeasurement<PlaneLandmarksPlugin>(registry, "plane_landmarks");
      !s) {
    return s;
  }
  if (Status s = detail::registerMeasurement<PlaneRelationsPlugin>(registry, "plane_relations");
      !s) {
    return s;
  }
  return detail::registerOutput<LandmarksOutput>(registry, "landmarks");
}

}  // namespace omnimapper::plugins
