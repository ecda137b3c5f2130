#include "pose_splicer.h"

#include "omnimapper/core/base/logger.h"
#include "pose_ops.h"

namespace omnimapper::core::detail {

PoseSplicer::PoseSplicer(const MapperOptions& options,
                         const std::vector<std::shared_ptr<PosePlugin>>& sources,
                         NoiseModel null_motion_noise)
    : options_(options), sources_(sources), null_noise_(std::move(null_motion_noise)) {}

bool PoseSplicer::queryLink(Timestamp a, Key ka, Timestamp b, Key kb, bool give_up_waiting,
                            NewLink& link, Counters& counters) const {
  link = NewLink{a, b, ka, kb, {}, {}, std::nullopt};
  const VariableType want = poseType(options_.dimension);
  bool waiting = false;
  for (const auto& source : sources_) {
    const RelativeMotion m = source->link(a, ka, b, kb);
    if (m.kind == RelativeMotion::Kind::kNotYetAvailable) {
      waiting = true;
      continue;
    }
    if (m.kind == RelativeMotion::Kind::kNever) continue;
    // A malformed answer is dropped rather than trusted: a wrong covariance
    // would silently mis-weight the whole chain.
    if (m.T_b0_b1.type() != want || !m.T_b0_b1.isValid() ||
        (m.T_world_b0 && (m.T_world_b0->type() != want || !m.T_world_b0->isValid()))) {
      ++counters.invalid;
      continue;
    }
    if (!m.factors.empty()) {
      // The source's own factors (IMU: pose, velocity, bias). Their keys are
      // checked by the backend when they are added.
      bool ok = true;
      for (const FactorPtr& f : m.factors) ok = ok && f != nullptr;
      for (const LinkVariable& v : m.variables) ok = ok && v.initial.isValid();
      if (!ok) {
        ++counters.invalid;
        continue;
      }
      for (const FactorPtr& f : m.factors) {
        link.factors.push_back({f, source->name(), m.T_b0_b1, false});
      }
      link.variables.insert(link.variables.end(), m.variables.begin(), m.variables.end());
      if (m.T_world_b0 && !link.T_world_a) link.T_world_a = m.T_world_b0;
      continue;
    }
    auto noise = NoiseModel::fromCovariance(m.covariance);
    if (!noise.ok() || noise->dim() != want.tangentDim()) {
      ++counters.invalid;
      continue;
    }
    link.factors.push_back(
        {makeBetween(ka, kb, m.T_b0_b1, *noise), source->name(), m.T_b0_b1, false});
  }
  if (waiting && !give_up_waiting) return false;
  if (waiting) ++counters.timeouts;
  if (link.factors.empty()) {
    // No source covers the interval: the null motion model (identity, weak)
    // keeps the chain connected so the graph never splits.
    const Variable identity = identityPose(options_.dimension);
    link.factors.push_back(
        {makeBetween(ka, kb, identity, null_noise_), kNullMotionName, identity, true});
  }
  return true;
}

bool PoseSplicer::plan(Timestamp t, Key key, bool give_up_waiting, Plan& plan,
                       Counters& counters) const {
  plan = Plan{t, key, std::nullopt, std::nullopt, false, {}};
  auto after = committed_.upper_bound(t);
  if (after != committed_.end()) plan.next = *after;
  if (after != committed_.begin()) plan.prev = *std::prev(after);
  plan.splice = plan.prev && plan.next;
  // Query into temporaries so a plan that must wait leaves no partial state.
  NewLink link;
  if (plan.prev) {
    if (!queryLink(plan.prev->first, plan.prev->second, t, key, give_up_waiting, link, counters)) {
      return false;
    }
    plan.links.push_back(std::move(link));
  }
  if (plan.next) {
    if (!queryLink(t, key, plan.next->first, plan.next->second, give_up_waiting, link, counters)) {
      return false;
    }
    plan.links.push_back(std::move(link));
  }
  return true;
}

std::optional<Variable> PoseSplicer::initialFromNeighbours(const Plan& plan,
                                                           const Backend& backend) const {
  for (const NewLink& link : plan.links) {
    // The first factor is a source's answer when one exists (null motion is
    // only added when there is none).
    const Variable& z = link.factors.front().z;
    if (link.kb == plan.key) {  // (prev, t): x_t = x_prev * z
      if (link.T_world_a) return composePoses(*link.T_world_a, z);
      if (auto prev = backend.estimate(link.ka)) return composePoses(*prev, z);
    } else {  // (t, next): x_t = x_next * z^-1
      if (auto next = backend.estimate(link.kb)) return composePoses(*next, inversePose(z));
    }
  }
  return std::nullopt;
}

void PoseSplicer::apply(const Plan& plan, Backend& backend, HighLevelGraph& graph,
                        Counters& counters) {
  if (plan.splice) {
    auto it = links_.find(plan.prev->first);
    if (it != links_.end()) {
      for (FactorId id : it->second.ids) {
        backend.removeFactor(id);
        graph.removeEdge(id);
      }
      counters.links_removed += it->second.ids.size();
      counters.null_removed += it->second.null_motion;
      counters.continuous_removed += it->second.ids.size() - it->second.null_motion;
      links_.erase(it);
    }
  }
  for (const NewLink& nl : plan.links) {
    Link link{nl.b, {}, 0};
    // A pose value from the source (its first link): the pose is in the
    // backend already, with the Mapper's generic initial value.
    if (nl.T_world_a && nl.ka != plan.key) {
      if (Status s = backend.setEstimate(nl.ka, *nl.T_world_a); !s) {
        namedLogger("core")->error("link {} -> {}: initial value of {} refused: {}",
                                   nl.ka.toString(), nl.kb.toString(), nl.ka.toString(),
                                   s.message());
      }
    }
    // The cluster variables first (velocity, bias at each end): a factor
    // needs its variables in the backend. The link on the other side of a
    // pose, or the spliced one, may have brought them already.
    for (const LinkVariable& v : nl.variables) {
      if (backend.hasVariable(v.key)) continue;
      if (Status s = backend.addVariable(v.key, v.initial); !s) {
        namedLogger("core")->error("link {} -> {}: variable {} refused by the backend: {}",
                                   nl.ka.toString(), nl.kb.toString(), v.key.toString(),
                                   s.message());
        continue;
      }
      graph.addVertex(GraphVertex{v.key, v.initial.type(), v.initial, true, v.time});
      graph.addToCluster(v.time, v.key);
      ++counters.link_variables;
    }
    for (const LinkFactor& lf : nl.factors) {
      auto id = backend.addFactor(lf.factor);
      if (!id.ok()) {
        // Keys and types were built by the mapper itself; a refusal here is a
        // backend problem, logged and counted, not a plugin error.
        namedLogger("core")->error("link {} -> {} from {} refused by the backend: {}",
                                   nl.ka.toString(), nl.kb.toString(), lf.source, id.error());
        continue;
      }
      FactorMetadata meta;
      meta.plugin = lf.source;
      meta.time = TimeRange::between(nl.a, nl.b);
      graph.addEdge(makeGraphEdge(*id, *lf.factor, meta, *meta.time));
      link.ids.push_back(*id);
      link.null_motion += lf.null_motion ? 1 : 0;
    }
    counters.links_added += link.ids.size();
    counters.null_added += link.null_motion;
    counters.continuous_added += link.ids.size() - link.null_motion;
    links_[nl.a] = std::move(link);
  }
  committed_.emplace(plan.t, plan.key);
}

void PoseSplicer::forget(Timestamp t) {
  committed_.erase(t);
  links_.erase(t);
}

}  // namespace omnimapper::core::detail
