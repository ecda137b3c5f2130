// Fuzz entries of the text formats read without a dataset reader: pose-graph
// files (g2o / TORO, io::parseGraph), trajectory files (every format
// io::parseTrajectory detects) and YAML configs (io::parseConfig). An
// accepted graph is also written back as g2o and read again, and its factors
// and chi2 are built, as `optimize` does before solving.
#include <string>

#include "fuzz_folder.h"
#include "fuzz_targets.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::fuzz {

namespace {

std::string asText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace

FuzzOutcome fuzzGraphFile(const std::uint8_t* data, std::size_t size) {
  io::GraphReadOptions options;
  if (size % 2 == 1) options.information_policy = io::InformationPolicy::kRepair;
  FuzzOutcome out;
  auto graph = io::parseGraph(asText(data, size), "fuzz.g2o", options);
  if (!graph.ok()) {
    out.error = graph.error();
    return out;
  }
  out.ok = true;
  out.elements = graph->edges.size() + graph->initial.size();
  (void)graph->toFactors();
  (void)graph->vertexIds();
  // chi2 needs every vertex; edges-only files have none.
  bool complete = true;
  for (std::uint64_t id : graph->vertexIds())
    complete = complete && graph->initial.contains(core::X(id));
  if (complete) (void)graph->chi2(graph->initial);
  (void)io::parseGraph(io::formatG2o(*graph), "fuzz.g2o (written back)", options);
  return out;
}

FuzzOutcome fuzzTrajectoryFile(const std::uint8_t* data, std::size_t size) {
  static const io::OrderPolicy kPolicies[] = {io::OrderPolicy::kFail, io::OrderPolicy::kSkip,
                                              io::OrderPolicy::kReorder};
  io::TrajectoryReadOptions options;
  options.order_policy = kPolicies[size % 3];
  if (size % 2 == 1) options.carmen_stamps = io::CarmenStampPolicy::kKeep;
  const std::string text = asText(data, size);
  (void)io::detectTrajectoryFormat(text, "fuzz.txt");
  FuzzOutcome out;
  io::TrajectoryReadStats stats;
  auto trajectory = io::parseTrajectory(text, "fuzz.txt", options, &stats);
  if (!trajectory.ok()) {
    out.error = trajectory.error();
    return out;
  }
  out.ok = true;
  out.elements = stats.poses_read;
  (void)io::formatTum(*trajectory);
  return out;
}

FuzzOutcome fuzzConfig(const std::uint8_t* data, std::size_t size) {
  FuzzOutcome out;
  // Relative dataset paths resolve against the scratch folder (nothing is read there).
  auto config = io::parseConfig(asText(data, size), "fuzz.yaml", ScratchFolder::root());
  if (!config.ok()) {
    out.error = config.error();
    return out;
  }
  if (core::Status s = config->validate(); !s) {
    out.error = s.message();
    return out;
  }
  out.ok = true;
  out.elements = 1;
  return out;
}

const std::vector<FuzzTarget>& fuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"carmen", fuzzCarmen},
      {"tum_rgbd", fuzzTumRgbd},
      {"pcd_sequence", fuzzPcdSequence},
      {"kaist", fuzzKaist},
      {"csv_log", fuzzCsvLog},
      {"kitti_velodyne", fuzzKittiVelodyne},
      {"seven_scenes", fuzzSevenScenes},
      {"redwood", fuzzRedwood},
      {"euroc", fuzzEuroc},
      {"g2o_reader", fuzzG2oReader},
      {"graph_file", fuzzGraphFile},
      {"trajectory_file", fuzzTrajectoryFile},
      {"config", fuzzConfig},
  };
  return targets;
}

}  // namespace omnimapper::fuzz
