// TsdfMeshOutput ("tsdf_mesh"): a triangle mesh of the scene from the depth
// frames at the *optimised* poses. Every core::RgbdFrame attached to a pose
// (rgbd_odometry's keyframes, attach_keyframes) is integrated into a
// truncated signed distance volume (Curless & Levoy, SIGGRAPH 1996) --
// Open3D's ScalableTSDFVolume, a voxel-block hash -- at
//   T_world_camera = estimate(pose) * T_base_sensor(stamp),
// and the zero level set is extracted by marching cubes (Lorensen & Cline
// 1987), coloured from the colour images:
//
//   <output_dir>/<basename>.ply   binary_little_endian PLY 1.0: vertex x y z
//                                 (float32) red green blue (uchar), face
//                                 vertex_indices (uchar count, int32 indices)
//
// The volume is rebuilt from the snapshot at each write, so the mesh always
// follows the latest poses (after a loop closure every frame moves with its
// keyframe). Keyframes only are kept, so memory is bounded by the keyframe
// count (~2 MB per 640x480 frame), not the frame count. Frames whose depth
// has no valid pixel integrate nothing; no frame at all writes an empty mesh
// (0 vertices, a warning). Written atomically (temporary + rename) in
// onFinish, with write_on_update also after every optimisation (costly).
// Threads: the Mapper's commit thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/plugin/file_output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct TsdfMeshOptions : core::FileOutputOptions {
  TsdfMeshOptions() : FileOutputOptions("mesh") {}
  double voxel = 0.01;               ///< m, voxel edge of the TSDF
  double truncation = 0.04;          ///< m, SDF truncation (3-5 voxels)
  double min_depth = 0.1;            ///< m, nearer depth is not integrated
  double max_depth = 4.0;            ///< m, farther depth is not integrated
  bool color = true;                 ///< integrate and write vertex colours
  std::vector<std::string> sensors;  ///< attached sensors used; empty: every RGB-D frame
  /// A bound against runaway meshes: more vertices than this is an error.
  int max_vertices = 50'000'000;

  /// truncation > voxel, max_depth > min_depth.
  core::Status validate() const;
};

/// A triangle mesh in the world frame.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;               ///< m
  std::vector<std::array<std::uint8_t, 3>> colors;     ///< RGB, empty or one per vertex
  std::vector<std::array<std::int32_t, 3>> triangles;  ///< vertex indices
  /// Edges used by exactly one triangle (holes and the border of the
  /// observed surface); 0 for a closed surface.
  std::size_t boundaryEdges() const;
};

struct TsdfMeshStats {
  std::size_t frames = 0;  ///< RGB-D frames integrated
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  double integrate_s = 0.0;  ///< CPU time of the integration
  double extract_s = 0.0;    ///< CPU time of marching cubes
};

/// Integrates every attached RGB-D frame of `snapshot` and extracts the mesh.
/// Error for a frame whose intrinsics, colour and depth disagree in size, a
/// missing sensor extrinsic, or more than max_vertices vertices.
core::Result<TriangleMesh> buildTsdfMesh(const core::MapSnapshot& snapshot,
                                         const TsdfMeshOptions& options,
                                         TsdfMeshStats* stats = nullptr);

/// Atomic binary PLY writer (vertices, optional colours, faces).
core::Status writeMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh);

class TsdfMeshOutput : public core::FileOutputPlugin<TsdfMeshOptions> {
 public:
  using FileOutputPlugin::FileOutputPlugin;
  static core::Result<TsdfMeshOptions> optionsFrom(const core::ParameterMap& params);
  static const core::ParamSchema<TsdfMeshOptions>& schema();
  const TsdfMeshStats& lastStats() const { return stats_; }

 private:
  core::Status write(const core::MapSnapshot& snapshot) override;
  TsdfMeshStats stats_;
};

core::Status registerTsdfMeshOutput(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
