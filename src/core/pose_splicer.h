// PoseSplicer: keeps the committed poses joined by continuous-source factors
// and splices late poses into committed intervals. Private to src/core.
//
// Invariant: every two consecutive committed poses (t_a, t_b) are joined by
// exactly one "link" -- the between factors of the pose sources that could
// answer for (t_a, t_b), or one null-motion factor -- and no other link
// factors exist. Committing a pose at t then needs, with its committed
// neighbours p < t < n:
//   neither     nothing (the first pose; the Mapper anchors it)
//   only p      link (p, t)                       -- the usual in-order case
//   only n      link (t, n)                       -- a pose before the start
//   both        remove link (p, n), add (p, t) and (t, n)   -- splicing
// so the information of every source over [p, n] is counted exactly once.
//
// Owned and used by the Mapper's commit thread only (not synchronised). Pose
// sources are queried from here without any Mapper lock held.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/high_level_graph.h"
#include "omnimapper/core/mapper/mapper_options.h"
#include "omnimapper/core/plugin/pose_plugin.h"

namespace omnimapper::core::detail {

/// Plugin name on null-motion link factors.
inline constexpr const char* kNullMotionName = "null_motion";

class PoseSplicer {
 public:
  struct LinkFactor {
    FactorPtr factor;
    std::string source;  ///< pose plugin name, or kNullMotionName
    Variable z;          ///< T_a_b
    bool null_motion = false;
  };
  struct NewLink {
    Timestamp a, b;
    Key ka, kb;
    std::vector<LinkFactor> factors;
    /// Variables of custom link factors (PosePlugin::link), added to the
    /// backend and the vertex cluster when not there yet.
    std::vector<LinkVariable> variables;
    /// A source's value of pose ka (RelativeMotion::T_world_b0).
    std::optional<Variable> T_world_a;
  };
  struct Plan {
    Timestamp t;
    Key key;
    std::optional<std::pair<Timestamp, Key>> prev, next;  ///< committed neighbours
    bool splice = false;                                  ///< remove link (prev, next)
    std::vector<NewLink> links;
  };
  struct Counters {
    std::size_t timeouts = 0;  ///< "not yet available" given up on
    std::size_t link_variables = 0;  ///< variables added by custom links
    std::size_t invalid = 0;   ///< wrong pose type or covariance not SPD
    std::size_t links_added = 0, links_removed = 0;
    std::size_t continuous_added = 0, continuous_removed = 0;
    std::size_t null_added = 0, null_removed = 0;
  };

  /// `sources` must outlive the splicer (the Mapper's list).
  PoseSplicer(const MapperOptions& options, const std::vector<std::shared_ptr<PosePlugin>>& sources,
              NoiseModel null_motion_noise);

  /// Plans the commit of pose (t, key). False when a source answered "not yet
  /// available" and `give_up_waiting` is false: the pose must wait.
  bool plan(Timestamp t, Key key, bool give_up_waiting, Plan& plan, Counters& counters) const;
  /// A good initial estimate from a committed neighbour's current estimate
  /// and the new link's measurement; nullopt without one.
  std::optional<Variable> initialFromNeighbours(const Plan& plan, const Backend& backend) const;
  /// Executes the plan: removes the spliced link from backend and graph, adds
  /// the new links, records the pose as committed. The pose variable must
  /// already be in the backend.
  void apply(const Plan& plan, Backend& backend, HighLevelGraph& graph, Counters& counters);

  /// Forgets the committed pose at t and the link that starts there (a
  /// bounded-history Mapper retiring it: the backend has marginalised both).
  void forget(Timestamp t);

  bool hasCommitted() const { return !committed_.empty(); }
  const std::map<Timestamp, Key>& committed() const { return committed_; }

 private:
  struct Link {
    Timestamp end;
    std::vector<FactorId> ids;
    std::size_t null_motion = 0;  ///< how many of ids are null-motion factors
  };
  /// Asks every source for (a, b). False when waiting.
  bool queryLink(Timestamp a, Key ka, Timestamp b, Key kb, bool give_up_waiting, NewLink& link,
                 Counters& counters) const;

  const MapperOptions& options_;
  const std::vector<std::shared_ptr<PosePlugin>>& sources_;
  NoiseModel null_noise_;
  std::map<Timestamp, Key> committed_;
  std::map<Timestamp, Link> links_;  ///< keyed by the link's start time
};

}  // namespace omnimapper::core::detail
