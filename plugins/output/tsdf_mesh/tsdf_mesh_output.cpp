#include "omnimapper/plugins/tsdf_mesh_output.h"

#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <unordered_map>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"
#include "stage_clock.h"

namespace omnimapper::plugins {

namespace {

namespace o3d = open3d;

std::string sizeOf(std::uint32_t w, std::uint32_t h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// Open3D's RGBDImage for one frame: depth in metres with every value outside
// [min_depth, max_depth] (and NaN) set to 0, which Open3D skips; colour as
// 3 x uint8 (grey when the frame has none, so the volume's colour type can
// stay fixed for the run).
o3d::geometry::RGBDImage toOpen3d(const core::RgbdFrame& f, const TsdfMeshOptions& o) {
  const int w = static_cast<int>(f.depth.width), h = static_cast<int>(f.depth.height);
  o3d::geometry::RGBDImage rgbd;
  rgbd.depth_.Prepare(w, h, 1, 4);
  float* depth = rgbd.depth_.PointerAs<float>();
  const auto min_d = static_cast<float>(o.min_depth), max_d = static_cast<float>(o.max_depth);
  for (std::size_t i = 0; i < f.depth.depth.size(); ++i) {
    const float z = f.depth.depth[i];
    depth[i] = std::isfinite(z) && z >= min_d && z <= max_d ? z : 0.0f;
  }
  rgbd.color_.Prepare(w, h, 3, 1);
  if (f.color.width == f.depth.width && f.color.height == f.depth.height &&
      f.color.format == core::Image::Format::kRgb8) {
    std::memcpy(rgbd.color_.data_.data(), f.color.bytes.data(), rgbd.color_.data_.size());
  } else {
    std::fill(rgbd.color_.data_.begin(), rgbd.color_.data_.end(), std::uint8_t{128});
  }
  return rgbd;
}

Status checkFrame(const core::RgbdFrame& f, const core::AttachedData& a) {
  const auto& k = f.intrinsics;
  const std::string where =
      "tsdf_mesh: the RGB-D frame of sensor '" + a.sensor + "' at " + a.stamp.toString() + " s";
  if (f.depth.format != core::Image::Format::kDepth32f ||
      f.depth.depth.size() != static_cast<std::size_t>(f.depth.width) * f.depth.height) {
    return Status::Error(where + " has no metric depth image");
  }
  if (k.width != f.depth.width || k.height != f.depth.height) {
    return Status::Error(where + ": depth " + sizeOf(f.depth.width, f.depth.height) +
                         " but intrinsics " + sizeOf(k.width, k.height));
  }
  if (!(k.fx > 0.0) || !(k.fy > 0.0)) return Status::Error(where + ": intrinsics fx, fy <= 0");
  if (f.color.width != 0 && (f.color.width != f.depth.width || f.color.height != f.depth.height ||
                             f.color.bytes.size() != 3u * f.color.width * f.color.height)) {
    return Status::Error(where + ": colour " + sizeOf(f.color.width, f.color.height) +
                         " does not match depth " + sizeOf(f.depth.width, f.depth.height));
  }
  return Status::Ok();
}

struct EdgeHash {
  std::size_t operator()(const std::pair<std::int32_t, std::int32_t>& e) const {
    return std::hash<std::uint64_t>()((static_cast<std::uint64_t>(e.first) << 32) ^
                                      static_cast<std::uint32_t>(e.second));
  }
};

}  // namespace

Status TsdfMeshOptions::validate() const {
  if (Status s = TsdfMeshOutput::schema().check(*this); !s) return s;
  if (!(truncation > voxel)) return Status::Error("tsdf_mesh: truncation must exceed voxel");
  if (!(max_depth > min_depth)) return Status::Error("tsdf_mesh: max_depth must exceed min_depth");
  return Status::Ok();
}

std::size_t TriangleMesh::boundaryEdges() const {
  std::unordered_map<std::pair<std::int32_t, std::int32_t>, int, EdgeHash> uses;
  for (const auto& t : triangles) {
    for (int i = 0; i < 3; ++i) {
      const std::int32_t a = t[i], b = t[(i + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::size_t n = 0;
  for (const auto& [edge, count] : uses) n += count == 1 ? 1 : 0;
  return n;
}

Result<TriangleMesh> buildTsdfMesh(const core::MapSnapshot& snapshot, const TsdfMeshOptions& o,
                                   TsdfMeshStats* stats) {
  TsdfMeshStats st;
  detail::StageClock clock;
  // Open3D's ScalableTSDFVolume: 16^3-voxel blocks in a hash map, allocated
  // only where depth is seen (Niessner et al., "Real-time 3D reconstruction
  // at scale using voxel hashing", SIGGRAPH Asia 2013, the same idea); its
  // Integrate() takes the *world-to-camera* extrinsic.
  o3d::pipelines::integration::ScalableTSDFVolume volume(
      o.voxel, o.truncation,
      o.color ? o3d::pipelines::integration::TSDFVolumeColorType::RGB8
              : o3d::pipelines::integration::TSDFVolumeColorType::NoColor);
  for (const core::AttachedData& a : *snapshot.attached) {
    if (!o.sensors.empty() &&
        std::find(o.sensors.begin(), o.sensors.end(), a.sensor) == o.sensors.end()) {
      continue;
    }
    const auto* frame = dynamic_cast<const core::RgbdFrame*>(a.data.get());
    if (frame == nullptr) continue;
    const core::Variable* v = snapshot.estimates.find(a.pose);
    if (v == nullptr) continue;  // marginalised without a retained estimate
    if (Status s = checkFrame(*frame, a); !s) return s;
    core::Pose3 T_base_sensor;
    if (snapshot.sensor_frames->contains(a.sensor)) {
      auto T = snapshot.sensor_frames->T_base_sensor3(a.sensor, a.stamp);
      if (!T.ok()) return Status::Error("tsdf_mesh: " + T.error());
      T_base_sensor = *T;
    }
    const core::Pose3 T_world_camera = core::poseAsPose3(*v) * T_base_sensor;
    const auto& k = frame->intrinsics;
    const o3d::camera::PinholeCameraIntrinsic intrinsic(
        static_cast<int>(k.width), static_cast<int>(k.height), k.fx, k.fy, k.cx, k.cy);
    try {
      volume.Integrate(toOpen3d(*frame, o), intrinsic, T_world_camera.inverse().matrix());
    } catch (const std::exception& e) {
      // Open3D reports bad input by throwing (utility::LogError).
      return Status::Error("tsdf_mesh: Open3D cannot integrate the frame at " + a.stamp.toString() +
                           " s: " + e.what());
    }
    ++st.frames;
  }
  st.integrate_s = clock.lap();
  TriangleMesh mesh;
  if (st.frames > 0) {
    std::shared_ptr<o3d::geometry::TriangleMesh> m;
    try {
      m = volume.ExtractTriangleMesh();
    } catch (const std::exception& e) {
      return Status::Error(std::string("tsdf_mesh: Open3D marching cubes failed: ") + e.what());
    }
    if (m->vertices_.size() > static_cast<std::size_t>(o.max_vertices)) {
      return Status::Error("tsdf_mesh: the mesh has " + std::to_string(m->vertices_.size()) +
                           " vertices > max_vertices = " + std::to_string(o.max_vertices) +
                           " (raise max_vertices or voxel)");
    }
    mesh.vertices.reserve(m->vertices_.size());
    for (const Eigen::Vector3d& p : m->vertices_) mesh.vertices.push_back(p.cast<float>());
    if (o.color && m->vertex_colors_.size() == m->vertices_.size()) {
      mesh.colors.reserve(m->vertex_colors_.size());
      for (const Eigen::Vector3d& c : m->vertex_colors_) {
        std::array<std::uint8_t, 3> rgb;
        for (int i = 0; i < 3; ++i) {
          rgb[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(c[i], 0.0, 1.0)));
        }
        mesh.colors.push_back(rgb);
      }
    }
    mesh.triangles.reserve(m->triangles_.size());
    for (const Eigen::Vector3i& t : m->triangles_) mesh.triangles.push_back({t[0], t[1], t[2]});
  }
  st.extract_s = clock.lap();
  st.vertices = mesh.vertices.size();
  st.triangles = mesh.triangles.size();
  if (stats != nullptr) *stats = st;
  return mesh;
}

Status writeMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh) {
  const bool color = !mesh.colors.empty() && mesh.colors.size() == mesh.vertices.size();
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment omnimapper tsdf_mesh\nelement vertex " +
      std::to_string(mesh.vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n" +
      (color ? "property uchar red\nproperty uchar green\nproperty uchar blue\n" : "") +
      "element face " + std::to_string(mesh.triangles.size()) +
      "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t header = out.size();
  const std::size_t vsize = 12 + (color ? 3 : 0);
  out.resize(header + mesh.vertices.size() * vsize + mesh.triangles.size() * 13);
  char* dst = out.data() + header;
  // x86/ARM are little-endian, as the header says.
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    std::memcpy(dst, mesh.vertices[i].data(), 12);
    if (color) std::memcpy(dst + 12, mesh.colors[i].data(), 3);
    dst += vsize;
  }
  for (const auto& t : mesh.triangles) {
    *dst++ = 3;
    std::memcpy(dst, t.data(), 12);
    dst += 12;
  }
  return io::writeFileAtomic(path, out);
}

const core::ParamSchema<TsdfMeshOptions>& TsdfMeshOutput::schema() {
  using O = TsdfMeshOptions;
  using R = core::ParamRange;
  return detail::schemaOnce<O>("tsdf_mesh", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.real("voxel", &O::voxel, R::openLow(0.0, 10.0), "m", "TSDF voxel edge");
    s.real("truncation", &O::truncation, R::openLow(0.0, 100.0), "m",
           "signed-distance truncation; > `voxel` (3-5 voxels)");
    s.real("min_depth", &O::min_depth, R::atLeast(0.0), "m", "nearer depth is not integrated");
    s.real("max_depth", &O::max_depth, R::openLow(0.0, 1000.0), "m",
           "farther depth is not integrated; > `min_depth`");
    s.flag("color", &O::color, "integrate the colour images and write vertex colours");
    s.names("sensors", &O::sensors, "attached RGB-D sensors to integrate; empty: all");
    s.integer("max_vertices", &O::max_vertices, 1, 2'000'000'000,
              "more mesh vertices than this is an error (memory bound)");
  });
}

Result<TsdfMeshOptions> TsdfMeshOutput::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(
      schema(), p, [](const TsdfMeshOptions& o, const core::ParameterMap& p) {
        if (!(o.truncation > o.voxel))
          return Status::Error(p.describeKey("truncation") + ": must exceed voxel");
        if (!(o.max_depth > o.min_depth))
          return Status::Error(p.describeKey("max_depth") + ": must exceed min_depth");
        return Status::Ok();
      });
}

Status TsdfMeshOutput::write(const core::MapSnapshot& snapshot) {
  auto mesh = buildTsdfMesh(snapshot, options_, &stats_);
  if (!mesh.ok()) return mesh.status();
  auto log = detail::logger("plugin." + name_);
  if (stats_.frames == 0) {
    log->warn(
        "{}: no RGB-D frame is attached to a pose (rgbd_odometry attach_keyframes?); "
        "the mesh is empty",
        name_);
  } else {
    log->info("{}: {} frames, {} vertices, {} triangles; CPU s: integrate {:.3f}, extract {:.3f}",
              name_, stats_.frames, stats_.vertices, stats_.triangles, stats_.integrate_s,
              stats_.extract_s);
  }
  return writeMeshPly(options_.output_dir / (options_.basename + ".ply"), *mesh);
}

Status registerTsdfMeshOutput(core::PluginRegistry& registry) {
  return detail::registerOutput<TsdfMeshOutput>(registry, "tsdf_mesh");
}

}  // namespace omnimapper::plugins
