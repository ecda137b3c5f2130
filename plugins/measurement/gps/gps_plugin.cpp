#include "omnimapper/plugins/gps_plugin.h"

#include <cmath>

#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

// `lever_arm` / `origin`: 2 or 3 numbers (a planar vector has z = 0).
Result<Eigen::Vector3d> vector3(const core::ParameterMap& p, const std::string& key) {
  auto v = p.getVector(key);
  if (!v.ok()) return v.status();
  if (v->size() != 2 && v->size() != 3) {
    return Status::Error(p.describeKey(key) +
                         ": expected 2 or 3 numbers (x, y[, z]) in metres, got " +
                         std::to_string(v->size()));
  }
  return Eigen::Vector3d((*v)[0], (*v)[1], v->size() == 3 ? (*v)[2] : 0.0);
}

// A `lever_arm` / `origin` parameter stored through `field` (an Eigen::Vector3d
// or an optional of one).
template <typename O, typename Field>
typename core::ParamSchema<O>::Custom vector3Param(Field field) {
  typename core::ParamSchema<O>::Custom spec;
  spec.type = "list of 2 or 3 numbers";
  spec.unit = "m";
  spec.range = "finite";
  spec.read = [field](const core::ParameterMap& p, const std::string& key, O& o) {
    auto v = vector3(p, key);
    if (!v.ok()) return v.status();
    field(o) = *v;
    return Status::Ok();
  };
  return spec;
}

std::string vectorText(const Eigen::Vector3d& v) {
  return "[" + core::formatNumber(v.x()) + ", " + core::formatNumber(v.y()) + ", " +
         core::formatNumber(v.z()) + "]";
}

}  // namespace

const core::ParamSchema<GpsOptions>& GpsPlugin::schema() {
  using O = GpsOptions;
  using core::ParamRange;
  return detail::schemaOnce<O>("gps", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors, "sensor ids of the fixes (reserved: set from `sensors`)");
    s.real("sigma", &O::sigma, ParamRange::openLow(0.0, 1e6), "m",
           "standard deviation of x and y when the fix has none");
    s.real("sigma_z", &O::sigma_z, ParamRange::closed(0.0, 1e6), "m",
           "vertical standard deviation (3D); 0: same as `sigma`");
    typename core::ParamSchema<O>::Custom lever =
        vector3Param<O>([](O& o) -> std::optional<Eigen::Vector3d>& { return o.lever_arm; });
    lever.default_of = [](const O& o) {
      return o.lever_arm ? vectorText(*o.lever_arm) : std::string("the sensor's extrinsic");
    };
    s.custom("lever_arm", lever, "antenna position in the base frame");
    typename core::ParamSchema<O>::Custom origin =
        vector3Param<O>([](O& o) -> Eigen::Vector3d& { return o.origin; });
    origin.default_of = [](const O& o) { return vectorText(o.origin); };
    s.custom("origin", origin,
             "subtracted from every fix, world frame (large UTM/ENU coordinates)");
    s.custom("robust", detail::robustKernelParam(&O::kernel),
             "robust kernel against outliers (multipath)");
    s.real("min_interval", &O::min_interval_s, ParamRange::closed(0.0, 1e9), "s",
           "a fix closer than this to the previous one used is skipped");
  });
}

Status GpsOptions::validate() const {
  if (sensors.empty()) return Status::Error("gps: no sensors to subscribe to (set `sensors`)");
  if (Status s = GpsPlugin::schema().check(*this); !s) return s;
  if (!origin.allFinite() || (lever_arm && !lever_arm->allFinite())) {
    return Status::Error("gps: origin and lever_arm must be finite");
  }
  return Status::Ok();
}

Result<GpsOptions> GpsPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(schema(), p);
}

Result<std::unique_ptr<GpsPlugin>> GpsPlugin::create(std::string name, const GpsOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<GpsPlugin>(new GpsPlugin(std::move(name), options));
}

Status GpsPlugin::process(const core::Element& element) {
  if (context_ == nullptr) return Status::Error("gps '" + name_ + "': process() before start()");
  const auto fix = element.rawAs<io::NumericRecord>();
  const std::string at = detail::locationOf(element) + ": gps '" + name_ + "': ";
  if (!fix) return Status::Error(at + "no numeric record (expected csv_log data with x,y[,z])");
  const int dim = context_->options().dimension;
  const auto x = fix->get("x"), y = fix->get("y"), z = fix->get("z");
  if (!x || !y || (dim == 3 && !z)) {
    return Status::Error(at + (dim == 3 ? "a 3D map needs columns x,y,z" : "needs columns x,y"));
  }
  if (options_.min_interval_s > 0.0 && last_used_ &&
      core::secondsBetween(*last_used_, element.stamp) < options_.min_interval_s) {
    ++skipped_;
    return Status::Ok();
  }

  // Per-fix sigmas win over the configured ones.
  Eigen::Vector3d sigma(options_.sigma, options_.sigma,
                        options_.sigma_z > 0.0 ? options_.sigma_z : options_.sigma);
  if (auto s = fix->get("sigma")) sigma.setConstant(*s);
  if (auto s = fix->get("sigma_x")) sigma.x() = *s;
  if (auto s = fix->get("sigma_y")) sigma.y() = *s;
  if (auto s = fix->get("sigma_z")) sigma.z() = *s;
  if (!(sigma.head(dim).minCoeff() > 0.0)) return Status::Error(at + "sigma must be > 0");

  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
  const auto& frames = context_->sensorFrames();
  if (options_.lever_arm) {
    lever = *options_.lever_arm;
  } else if (frames.contains(element.sensor)) {
    auto T_bs = frames.T_base_sensor3(element.sensor, element.stamp);
    if (!T_bs.ok()) return Status::Error(at + T_bs.error());
    lever = T_bs->translation();
  }
  const Eigen::Vector3d z_world = Eigen::Vector3d(*x, *y, z.value_or(0.0)) - options_.origin;

  const core::Key key = context_->getSymbolAtTime(element.stamp);
  core::FactorPtr factor;
  if (dim == 2) {
    auto noise = core::NoiseModel::fromSigmas(sigma.head<2>());
    if (!noise.ok()) return Status::Error(at + noise.error());
    factor = std::make_shared<core::PositionFactor2>(key, z_world.head<2>(), lever.head<2>(),
                                                     *noise, options_.kernel);
  } else {
    auto noise = core::NoiseModel::fromSigmas(sigma);
    if (!noise.ok()) return Status::Error(at + noise.error());
    factor = std::make_shared<core::PositionFactor3>(key, z_world, lever, *noise, options_.kernel);
  }
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::at(element.stamp);
  meta.source_elements = {element.id};
  if (Status s = context_->addFactor(std::move(factor), std::move(meta)); !s) {
    return Status::Error(at + s.message());
  }
  last_used_ = element.stamp;
  ++used_;
  return Status::Ok();
}

Status registerGpsPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin(
      "gps", detail::factoryOf<core::MeasurementPlugin, GpsPlugin>(), GpsPlugin::schema().table());
}

}  // namespace omnimapper::plugins
