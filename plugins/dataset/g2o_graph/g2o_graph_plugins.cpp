#include "omnimapper/plugins/g2o_graph_plugins.h"

#include <Eigen/Cholesky>
#include <cstdlib>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/plugins/g2o_graph_reader.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Pose2;
using core::Pose3;
using core::RelativeMotion;

namespace {

// An empty `sensors` list subscribes to the reader's one sensor.
std::vector<std::string> sensorsOrDefault(std::vector<std::string> sensors) {
  if (sensors.empty()) sensors.push_back(kGraphSensor);
  return sensors;
}

constexpr const char* kSensorsDoc = "the elements it receives (reserved: set from `sensors`)";

// The raw data as one of the two payloads, or an error naming the element.
// The checks both plugins make on each element: started, a g2o_graph payload
// (vertex or edge), and a graph of the Mapper's dimension.
Status graphElement(const core::Element& e, const core::MapperContext* context,
                    const std::string& plugin, std::shared_ptr<const G2oVertexData>* vertex,
                    std::shared_ptr<const G2oEdgeData>* edge) {
  if (context == nullptr) return Status::Error(plugin + ": process() before start()");
  *vertex = e.rawAs<G2oVertexData>();
  *edge = e.rawAs<G2oEdgeData>();
  if (!*vertex && !*edge) {
    return Status::Error(plugin + ": element " + std::to_string(e.id) + " of sensor '" + e.sensor +
                         "' (" + detail::locationOf(e) +
                         ") is not a g2o_graph vertex or edge (use the g2o_graph reader)");
  }
  const int graph_dimension = *vertex ? (*vertex)->dimension : (*edge)->dimension;
  if (graph_dimension != context->options().dimension) {
    return Status::Error(plugin + ": the graph is " + std::to_string(graph_dimension) +
                         "D but mapper.dimension is " +
                         std::to_string(context->options().dimension) + " (set it to " +
                         std::to_string(graph_dimension) + ")");
  }
  return Status::Ok();
}

}  // namespace

// ---- graph_odometry -------------------------------------------------------------------

const core::ParamSchema<GraphOdometryOptions>& GraphOdometryPlugin::schema() {
  static const core::ParamSchema<GraphOdometryOptions> s =
      core::ParamSchema<GraphOdometryOptions>("graph_odometry")
          .names("sensors", &GraphOdometryOptions::sensors, kSensorsDoc);
  return s;
}

Result<std::unique_ptr<GraphOdometryPlugin>> GraphOdometryPlugin::create(
    std::string name, const core::ParameterMap& params) {
  auto o = schema().read(params);
  if (!o.ok()) return o.status();
  return std::unique_ptr<GraphOdometryPlugin>(
      new GraphOdometryPlugin(std::move(name), sensorsOrDefault(std::move(o->sensors))));
}

Status GraphOdometryPlugin::start(core::MapperContext& context) {
  context_ = &context;
  return Status::Ok();
}

Status GraphOdometryPlugin::process(const core::Element& element) {
  const std::string who = "graph_odometry '" + name_ + "'";
  std::shared_ptr<const G2oVertexData> vertex;
  std::shared_ptr<const G2oEdgeData> edge;
  if (Status s = graphElement(element, context_, who, &vertex, &edge); !s) return s;
  if (vertex) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_ = latest_ ? std::max(*latest_, element.stamp) : element.stamp;
    }
    context_->getSymbolAtTime(element.stamp);  // outside mutex_: the Mapper calls relativePose()
    return Status::Ok();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  latest_ = latest_ ? std::max(*latest_, element.stamp) : element.stamp;
  if (!edge->chain) return Status::Ok();

  // covariance = information^-1 (symmetrised: the noise model checks symmetry).
  Eigen::LLT<Eigen::MatrixXd> llt(edge->information);
  if (llt.info() != Eigen::Success) {
    return Status::Error(who + ": " + detail::locationOf(element) + ": edge " +
                         std::to_string(edge->from) + " -> " + std::to_string(edge->to) +
                         ": information matrix is not positive definite");
  }
  const auto n = edge->information.rows();
  Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(n, n));
  cov = 0.5 * (cov + cov.transpose()).eval();

  const bool forward = edge->from_index < edge->to_index;
  const Timestamp t0 = forward ? edge->from_stamp : edge->to_stamp;
  const Timestamp t1 = forward ? edge->to_stamp : edge->from_stamp;
  Link link{t1, {}, cov};
  // An edge stored i+1 -> i is inverted. With z_true = z Exp(d), z^-1 is
  // perturbed by -Ad(z) d on the right, so the covariance maps through
  // Ad(z) (first order; exact for the 2D and 3D means).
  if (edge->dimension == 2) {
    if (forward) {
      link.T_0_1 = core::Variable::fromPose2(edge->z2);
    } else {
      link.T_0_1 = core::Variable::fromPose2(edge->z2.inverse());
      const Eigen::Matrix3d ad = edge->z2.Adjoint();
      link.covariance = ad * cov * ad.transpose();
    }
  } else {
    if (forward) {
      link.T_0_1 = core::Variable::fromPose3(edge->z3);
    } else {
      link.T_0_1 = core::Variable::fromPose3(edge->z3.inverse());
      // The covariance's rotation block is in quaternion-vector units (half
      // the rotation vector): to tangent units, through the adjoint, and back.
      Eigen::Matrix<double, 6, 1> scale;
      scale << 1, 1, 1, 2, 2, 2;
      const Eigen::Matrix<double, 6, 6> S = scale.asDiagonal();
      const Eigen::Matrix<double, 6, 6> S_inv = scale.cwiseInverse().asDiagonal();
      const Eigen::Matrix<double, 6, 6> ad = edge->z3.Adjoint();
      link.covariance = S_inv * ad * S * cov * S * ad.transpose() * S_inv;
    }
  }
  link.covariance = 0.5 * (link.covariance + link.covariance.transpose()).eval();
  links_.emplace(t0, std::move(link));
  return Status::Ok();
}

RelativeMotion GraphOdometryPlugin::relativePose(Timestamp t0, Timestamp t1) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = links_.find(t0);
  if (it != links_.end()) {
    if (it->second.t1 != t1) return RelativeMotion::never();  // not consecutive vertices
    const Link& l = it->second;
    if (l.T_0_1.type() == core::VariableType::pose2()) {
      return RelativeMotion::available(l.T_0_1.pose2(), Eigen::Matrix3d(l.covariance));
    }
    return RelativeMotion::available(l.T_0_1.pose3(), Eigen::Matrix<double, 6, 6>(l.covariance));
  }
  // The chain edge ending at t1 comes with t1's elements; until then it may still come.
  if (!latest_ || t1 > *latest_) return RelativeMotion::notYetAvailable();
  return RelativeMotion::never();
}

std::size_t GraphOdometryPlugin::chainEdges() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return links_.size();
}

// ---- graph_edges ----------------------------------------------------------------------

const core::ParamSchema<GraphEdgesOptions>& GraphEdgesPlugin::schema() {
  using O = GraphEdgesOptions;
  return detail::schemaOnce<O>("graph_edges", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors, kSensorsDoc);
    s.custom("robust", detail::robustKernelParam(&O::kernel),
             "robust kernel on its factors (the χ² reported stays without it)");
    s.flag("include_chain", &O::include_chain,
           "also add the chain edges (for runs without `graph_odometry`)");
  });
}

Result<std::unique_ptr<GraphEdgesPlugin>> GraphEdgesPlugin::create(
    std::string name, const core::ParameterMap& params) {
  auto o = schema().read(params);
  if (!o.ok()) return o.status();
  return std::unique_ptr<GraphEdgesPlugin>(new GraphEdgesPlugin(
      std::move(name), sensorsOrDefault(std::move(o->sensors)), o->kernel, o->include_chain));
}

Status GraphEdgesPlugin::start(core::MapperContext& context) {
  context_ = &context;
  return Status::Ok();
}

Status GraphEdgesPlugin::process(const core::Element& element) {
  const std::string who = "graph_edges '" + name_ + "'";
  std::shared_ptr<const G2oVertexData> vertex;
  std::shared_ptr<const G2oEdgeData> edge;
  if (Status s = graphElement(element, context_, who, &vertex, &edge); !s) return s;
  if (vertex) {
    context_->getSymbolAtTime(element.stamp);
    return Status::Ok();
  }
  if (edge->chain && !include_chain_) return Status::Ok();  // graph_odometry's

  const std::string at = who + ": " + detail::locationOf(element) + ": edge " +
                         std::to_string(edge->from) + " -> " + std::to_string(edge->to) + ": ";
  auto noise = core::NoiseModel::fromInformation(edge->information);
  if (!noise.ok()) return Status::Error(at + noise.error());
  const core::Key a = context_->getSymbolAtTime(edge->from_stamp);
  const core::Key b = context_->getSymbolAtTime(edge->to_stamp);
  core::FactorPtr factor;
  if (edge->dimension == 2) {
    factor = std::make_shared<core::BetweenPose2Factor>(a, b, edge->z2, *noise, kernel_);
  } else {
    factor = std::make_shared<core::BetweenPose3Factor>(a, b, edge->z3, *noise, kernel_);
  }
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::between(edge->from_stamp, edge->to_stamp);
  meta.source_elements = {element.id};
  const std::size_t gap = edge->from_index > edge->to_index ? edge->from_index - edge->to_index
                                                            : edge->to_index - edge->from_index;
  meta.loop_closure = gap > 1;
  if (Status s = context_->addFactor(std::move(factor), std::move(meta)); !s) {
    return Status::Error(at + s.message());
  }
  ++added_;
  return Status::Ok();
}

// ---- registration ---------------------------------------------------------------------

Status registerG2oGraphPlugins(core::PluginRegistry& registry) {
  if (Status s = registry.registerDatasetReader(
          "g2o_graph", detail::readerFactory(&G2oGraphReader::optionsFrom, &G2oGraphReader::open));
      !s) {
    return s;
  }
  if (Status s = registry.registerPosePlugin(
          "graph_odometry", detail::paramsFactoryOf<core::PosePlugin, GraphOdometryPlugin>(),
          GraphOdometryPlugin::schema().table());
      !s) {
    return s;
  }
  return registry.registerMeasurementPlugin(
      "graph_edges", detail::paramsFactoryOf<core::MeasurementPlugin, GraphEdgesPlugin>(),
      GraphEdgesPlugin::schema().table());
}

}  // namespace omnimapper::plugins
