// Reading and writing pose-graph files: g2o (VERTEX_SE2, EDGE_SE2,
// VERTEX_SE3:QUAT, EDGE_SE3:QUAT, FIX; full upper-triangular information) and
// TORO 2D (VERTEX2, EDGE2; information in TORO order I11 I12 I22 I33 I13 I23).
// The format is detected from the content (the first record tag). Files are
// read through io::LineSource: plain, gzip or bzip2 (graph.g2o.gz,
// graph.g2o.bz2), chosen by their first bytes, not their name.
//
// Errors name the file, the 1-based line and what was expected, e.g.
// "graph.g2o:12: EDGE_SE2 expects 11 numbers after the tag, found 9".
// A file with VERTEX records must declare every vertex its edges name (an
// edge to an undeclared vertex is an error at the edge's line); a file with
// edges only (no VERTEX record at all) is read as an edges-only graph, whose
// guess the caller builds along a spanning tree. Quaternions must have unit
// norm within io::kQuaternionNormTolerance (trajectory_file.h), as for trajectories.
#pragma once

#include <filesystem>
#include <string>

#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

enum class GraphFormat { kAuto, kG2o, kToro };

/// What to do with an edge whose information matrix is not positive definite.
enum class InformationPolicy {
  kReject,  ///< fail with the file and line (default)
  kRepair,  ///< clamp eigenvalues to a small positive floor, count in repaired_edges
};

struct GraphReadOptions {
  GraphFormat format = GraphFormat::kAuto;
  InformationPolicy information_policy = InformationPolicy::kReject;
  /// Absurd-value bounds (the input policy, docs/config.md): a vertex or edge
  /// pose number (translation in m, angle in rad) whose magnitude exceeds
  /// max_abs_pose, or an information entry above max_abs_information, is an
  /// error naming file:line and the field. Such values are finite but make
  /// every chi2 inf or a 300-digit number.
  double max_abs_pose = 1e9;
  double max_abs_information = 1e18;
};

core::Result<core::PoseGraph> readGraphFile(const std::filesystem::path& path,
                                            const GraphReadOptions& options = GraphReadOptions());
/// Parses text as if read from a file named `name` (for errors).
core::Result<core::PoseGraph> parseGraph(const std::string& text, const std::string& name,
                                         const GraphReadOptions& options = GraphReadOptions());

/// Writes g2o: one VERTEX line per vertex of `values` (or of graph.initial
/// when values is null), FIX lines, and every edge with its information, all
/// numbers with 17 significant digits. Written atomically (temp + rename).
core::Status writeG2o(const std::filesystem::path& path, const core::PoseGraph& graph,
                      const core::Values* values = nullptr);
std::string formatG2o(const core::PoseGraph& graph, const core::Values* values = nullptr);

}  // namespace omnimapper::io
