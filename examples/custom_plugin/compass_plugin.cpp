#include "compass_plugin.h"

#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/io/numeric_record.h"

namespace compass_example {

HeadingFactor::HeadingFactor(core::Key pose, double heading, core::NoiseModel noise)
    : core::Factor({pose}, {core::VariableType::pose2()}, std::move(noise)), heading_(heading) {}

bool HeadingFactor::evaluateError(const double* const* x, double* error,
                                  double* const* jacobians) const {
  // Pose2 ambient layout (x, y, theta); the retraction adds d_theta to theta,
  // so the tangent Jacobian is (0, 0, 1).
  error[0] = core::wrapAngle(x[0][2] - heading_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    jacobians[0][0] = 0.0;
    jacobians[0][1] = 0.0;
    jacobians[0][2] = 1.0;
  }
  return true;
}

core::Status CompassPlugin::start(core::MapperContext& context) {
  if (context.options().dimension != 2) return core::Status::Error("compass: 2D maps only");
  context_ = &context;
  return core::Status::Ok();
}

core::Status CompassPlugin::process(const core::Element& element) {
  const auto record = element.rawAs<omnimapper::io::NumericRecord>();
  const auto heading = record ? record->get("heading") : std::nullopt;
  if (!heading) {
    return core::Status::Error(element.location.toString() + ": compass needs a 'heading' column");
  }
  const double sigma = record->get("sigma").value_or(sigma_);
  auto noise = core::NoiseModel::isotropic(1, sigma);
  if (!noise) return core::Status::Error(element.location.toString() + ": " + noise.error());
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::at(element.stamp);
  meta.source_elements = {element.id};
  meta.measurement = Eigen::VectorXd::Constant(1, *heading);  // for the graph export
  const core::Key key = context_->getSymbolAtTime(element.stamp);
  return context_->addFactor(std::make_shared<HeadingFactor>(key, *heading, *noise), meta);
}

namespace {

// The parameters, declared once: the factory reads them (unknown keys and
// out-of-range values are errors naming key and line) and the registry keeps
// the table for `--describe`.
struct CompassOptions {
  std::vector<std::string> sensors{"compass"};
  double sigma = 0.05;  ///< rad
};

const core::ParamSchema<CompassOptions>& compassSchema() {
  static const core::ParamSchema<CompassOptions> schema =
      core::ParamSchema<CompassOptions>("compass")
          .names("sensors", &CompassOptions::sensors, "sensor ids of the compass records")
          .real("sigma", &CompassOptions::sigma, core::ParamRange::openLow(0.0, 10.0), "rad",
                "heading standard deviation when a record has no `sigma` column");
  return schema;
}

}  // namespace

core::Status registerCompassPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin(
      "compass",
      [](const std::string& name,
         const core::ParameterMap& p) -> core::Result<std::unique_ptr<core::MeasurementPlugin>> {
        auto options = compassSchema().read(p);
        if (!options) return options.status();
        return std::unique_ptr<core::MeasurementPlugin>(
            std::make_unique<CompassPlugin>(name, options->sensors, options->sigma));
      },
      compassSchema().table());
}

}  // namespace compass_example
