#include "omnimapper/plugins/gps_plugin.h"

#include <cmath>

#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/io/numeric_record.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Result;
using core::Status;

Status GpsOptions::validate() const {
  if (sensors.empty()) return Status::Error("gps: no sensors to subscribe to (set `sensors`)");
  if (!(sigma > 0.0 && sigma <= 1e6)) return Status::Error("gps: sigma must be in (0, 1e6] m");
  if (!(sigma_z >= 0.0 && sigma_z <= 1e6))
    return Status::Error("gps: sigma_z must be in [0, 1e6] m");
  if (!(min_interval_s >= 0.0 && std::isfinite(min_interval_s))) {
    return Status::Error("gps: min_interval must be >= 0 s");
  }
  if (!origin.allFinite() || (lever_arm && !lever_arm->allFinite())) {
    return Status::Error("gps: origin and lever_arm must be finite");
  }
  return Status::Ok();
}

Result<GpsOptions> GpsPlugin::optionsFrom(const core::ParameterMap& p) {
  if (Status s = p.checkKnownKeys(
          {"sensors", "sigma", "sigma_z", "lever_arm", "origin", "robust", "min_interval"});
      !s) {
    return s;
  }
  GpsOptions o;
  auto sensors = p.getString("sensors", "");
  if (!sensors.ok()) return sensors.status();
  o.sensors = detail::splitList(*sensors);
  auto sigma = detail::getDoubleInRange(p, "sigma", o.sigma, 0.0, 1e6, false);
  if (!sigma.ok()) return sigma.status();
  o.sigma = *sigma;
  auto sigma_z = detail::getDoubleInRange(p, "sigma_z", o.sigma_z, 0.0, 1e6, true);
  if (!sigma_z.ok()) return sigma_z.status();
  o.sigma_z = *sigma_z;
  // 2 or 3 numbers (a planar lever arm / origin has z = 0).
  auto vector3 = [&p](const std::string& key) -> Result<std::optional<Eigen::Vector3d>> {
    if (!p.contains(key)) return std::optional<Eigen::Vector3d>();
    auto v = p.getVector(key);
    if (!v.ok()) return v.status();
    if (v->size() != 2 && v->size() != 3) {
      return Status::Error(p.describeKey(key) +
                           ": expected 2 or 3 numbers (x, y[, z]) in metres, got " +
                           std::to_string(v->size()));
    }
    return std::optional<Eigen::Vector3d>(
        Eigen::Vector3d((*v)[0], (*v)[1], v->size() == 3 ? (*v)[2] : 0.0));
  };
  auto lever = vector3("lever_arm");
  if (!lever.ok()) return lever.status();
  o.lever_arm = *lever;
  auto origin = vector3("origin");
  if (!origin.ok()) return origin.status();
  if (*origin) o.origin = **origin;
  auto robust = p.getString("robust", "none");
  if (!robust.ok()) return robust.status();
  auto kernel = core::RobustKernel::parse(*robust);
  if (!kernel.ok()) return Status::Error(p.describeKey("robust") + ": " + kernel.error());
  o.kernel = *kernel;
  auto interval = detail::getDoubleInRange(p, "min_interval", 0.0, 0.0, 1e9, true);
  if (!interval.ok()) return interval.status();
  o.min_interval_s = *interval;
  if (Status s = o.validate(); !s) return Status::Error(p.context() + ": " + s.message());
  return o;
}

Result<std::unique_ptr<GpsPlugin>> GpsPlugin::create(std::string name, const GpsOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<GpsPlugin>(new GpsPlugin(std::move(name), options));
}

Status GpsPlugin::start(core::Mapper& mapper) {
  mapper_ = &mapper;
  return Status::Ok();
}

Status GpsPlugin::process(const core::Element& element) {
  if (mapper_ == nullptr) return Status::Error("gps '" + name_ + "': process() before start()");
  const auto fix = element.rawAs<io::NumericRecord>();
  const std::string at = detail::locationOf(element) + ": gps '" + name_ + "': ";
  if (!fix) return Status::Error(at + "no numeric record (expected csv_log data with x,y[,z])");
  const int dim = mapper_->options().dimension;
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
  const auto& frames = mapper_->sensorFrames();
  if (options_.lever_arm) {
    lever = *options_.lever_arm;
  } else if (frames.contains(element.sensor)) {
    auto T_bs = frames.T_base_sensor3(element.sensor, element.stamp);
    if (!T_bs.ok()) return Status::Error(at + T_bs.error());
    lever = T_bs->translation();
  }
  const Eigen::Vector3d z_world = Eigen::Vector3d(*x, *y, z.value_or(0.0)) - options_.origin;

  const core::Key key = mapper_->getSymbolAtTime(element.stamp);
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
  if (Status s = mapper_->addFactor(std::move(factor), std::move(meta)); !s) {
    return Status::Error(at + s.message());
  }
  last_used_ = element.stamp;
  ++used_;
  return Status::Ok();
}

Status registerGpsPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin("gps", detail::factoryOf<core::MeasurementPlugin, GpsPlugin>());
}

}  // namespace omnimapper::plugins
