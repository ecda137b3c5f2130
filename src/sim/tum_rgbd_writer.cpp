// TUM RGB-D output (tum_rgbd/), laid out as the TUM benchmark's extracted
// sequences (Sturm et al., IROS 2012): rgb/<stamp>.png (8-bit colour),
// depth/<stamp>.png (16-bit, depth_m * 5000, 0 = no measurement), rgb.txt,
// depth.txt, groundtruth.txt (camera pose), accelerometer.txt, plus
// camera.yaml with the intrinsics actually used. This is the only file of
// the simulator that uses OpenCV (PNG encoding).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "omnimapper/io/atomic_file.h"
#include "omnimapper/sim/sensor_models.h"
#include "sim_context.h"

namespace omnimapper::sim::detail {

namespace {

constexpr double kDepthFactor = 5000.0;  // TUM: a value of 5000 is one metre

core::Status writePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  // Fixed compression level, so the bytes do not depend on OpenCV's default.
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 3};
  if (!cv::imencode(".png", image, buf, params)) {
    return core::Status::Error("cannot encode PNG for '" + path.string() + "'");
  }
  return io::writeFileAtomic(path, std::string(buf.begin(), buf.end()));
}

std::string tumHeader(const char* what, const char* columns) {
  return std::string("# ") + what + "\n# file: 'omnimapper_simulate.bag'\n# " + columns + "\n";
}

// The rendered colour image as OpenCV's BGR.
cv::Mat colourImage(const World& world, const core::Pose3& T_wc, const CameraIntrinsics& K) {
  const std::vector<std::uint8_t> rgb = renderColour(world, T_wc, K);
  cv::Mat bgr(K.height, K.width, CV_8UC3);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const std::size_t i = (static_cast<std::size_t>(v) * K.width + u) * 3;
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(rgb[i + 2], rgb[i + 1], rgb[i]);
    }
  }
  return bgr;
}

// The rendered depth with Kinect-like axial noise, sigma = k z^2 (Khoshelham &
// Elberink 2012), as TUM's 16-bit depth (0: no measurement). Draws one noise
// sample per pixel in row order, so the output is fixed by the seed.
cv::Mat noisyDepthImage(const World& world, const core::Pose3& T_wc, const CameraIntrinsics& K,
                        const RgbdOptions& o, Rng& rng) {
  const std::vector<float> depth = renderDepth(world, T_wc, K, o.max_depth * 2.0);
  cv::Mat d16(K.height, K.width, CV_16UC1);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double z = depth[static_cast<std::size_t>(v) * K.width + u];
      const double noisy = z + rng.normal(o.depth_sigma_per_m2 * z * z);
      std::uint16_t value = 0;
      if (z > 0.0 && noisy >= o.min_depth && noisy <= o.max_depth) {
        value = static_cast<std::uint16_t>(std::min(65535.0, std::round(noisy * kDepthFactor)));
      }
      d16.at<std::uint16_t>(v, u) = value;
    }
  }
  return d16;
}

// The specific force at the camera, in the camera frame: the base's plus the
// lever-arm terms alpha x r + w x (w x r).
Eigen::Vector3d specificForceAtCamera(const Kinematics& kin, const core::Pose3& T_base_cam) {
  const Eigen::Matrix3d R_cam_base = T_base_cam.rotationMatrix().transpose();
  const Eigen::Vector3d& r = T_base_cam.translation();
  const Eigen::Vector3d w = kin.angular_velocity, alpha(0.0, 0.0, kin.yaw_accel);
  return R_cam_base * (kin.specific_force + alpha.cross(r) + w.cross(w.cross(r)));
}

// groundtruth.txt: the camera (optical frame) pose, TUM's own layout, at the
// ground-truth rate and at every image stamp.
std::string groundTruthText(const SimContext& ctx, const std::vector<Micros>& rgb_st,
                            const std::vector<Micros>& depth_st, const core::Pose3& T_base_cam) {
  std::set<Micros> gt_st(rgb_st.begin(), rgb_st.end());
  gt_st.insert(depth_st.begin(), depth_st.end());
  for (Micros s : ctx.stamps(ctx.cfg.time.gt_rate_hz)) gt_st.insert(s);
  std::string gt_txt = tumHeader("ground truth trajectory", "timestamp tx ty tz qx qy qz qw");
  for (Micros s : gt_st) {
    const core::Pose3 T = ctx.gt.pose(ctx.seconds(s)) * T_base_cam;
    const Eigen::Vector3d& p = T.translation();
    const Eigen::Quaterniond& q = T.rotation();
    appendf(&gt_txt, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", ctx.unixSeconds(s).c_str(), p.x(),
            p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  }
  return gt_txt;
}

// camera.yaml: the intrinsics and the mount actually used.
std::string cameraYaml(const CameraIntrinsics& K, const core::Pose3& T_base_cam) {
  std::string cam =
      "# Pinhole intrinsics of the simulated camera: TUM freiburg1 scaled to the image size.\n";
  appendf(&cam,
          "camera:\n  fx: %.6f\n  fy: %.6f\n  cx: %.6f\n  cy: %.6f\n  width: %d\n  height: %d\n",
          K.fx, K.fy, K.cx, K.cy, K.width, K.height);
  appendf(&cam, "  depth_factor: %g\n  distortion: [0, 0, 0, 0, 0]\n", kDepthFactor);
  const Eigen::Vector3d& r = T_base_cam.translation();
  const Eigen::Quaterniond& qc = T_base_cam.rotation();
  appendf(
      &cam,
      "# T_base_camera (optical frame: z forward, x right, y down): [tx, ty, tz, qx, qy, qz, qw]\n"
      "T_base_camera: [%.9f, %.9f, %.9f, %.9f, %.9f, %.9f, %.9f]\n",
      r.x(), r.y(), r.z(), qc.x(), qc.y(), qc.z(), qc.w());
  return cam;
}

}  // namespace

core::Status writeTumRgbd(const SimContext& ctx, const std::filesystem::path& dir) {
  const RgbdOptions& o = ctx.cfg.rgbd;
  for (const auto& d : {dir, dir / "rgb", dir / "depth"}) {
    if (core::Status s = makeDirs(d); !s.ok()) {
      return s;
    }
  }
  const CameraIntrinsics K = CameraIntrinsics::freiburg1(o.width, o.height);
  const core::Pose3 T_base_cam = cameraMount(o);
  std::vector<Micros> rgb_st = ctx.stamps(o.rate_hz);
  if (o.max_frames > 0 && rgb_st.size() > static_cast<std::size_t>(o.max_frames)) {
    rgb_st.resize(o.max_frames);
  }
  const Micros offset = static_cast<Micros>(std::llround(o.depth_offset_s * 1e6));
  const Micros end = static_cast<Micros>(std::floor(ctx.gt.duration() * 1e6));
  std::vector<Micros> depth_st;
  for (Micros s : rgb_st) {
    if (s + offset >= 0 && s + offset <= end) {
      depth_st.push_back(s + offset);
    }
  }
  Rng rng(ctx.cfg.seed, "tum_rgbd.depth");
  Rng arng(ctx.cfg.seed, "tum_rgbd.accelerometer");
  std::string rgb_txt = tumHeader("color images", "timestamp filename");
  std::string depth_txt = tumHeader("depth maps", "timestamp filename");
  std::string acc_txt = tumHeader("accelerometer data", "timestamp ax ay az");
  for (Micros s : rgb_st) {
    const double t = ctx.seconds(s);
    const std::string ts = ctx.unixSeconds(s);
    const core::Pose3 T_wc = ctx.gt.pose(t) * T_base_cam;
    const cv::Mat bgr = colourImage(ctx.scenario.world, T_wc, K);
    if (core::Status st = writePng(dir / "rgb" / (ts + ".png"), bgr); !st.ok()) {
      return st;
    }
    rgb_txt += ts + " rgb/" + ts + ".png\n";
    const Eigen::Vector3d f = specificForceAtCamera(ctx.gt.kinematics(t), T_base_cam);
    const double n0 = arng.normal(o.accel_sigma), n1 = arng.normal(o.accel_sigma),
                 n2 = arng.normal(o.accel_sigma);
    appendf(&acc_txt, "%s %.6f %.6f %.6f\n", ts.c_str(), f.x() + n0, f.y() + n1, f.z() + n2);
  }
  for (Micros s : depth_st) {
    const std::string ts = ctx.unixSeconds(s);
    const core::Pose3 T_wc = ctx.gt.pose(ctx.seconds(s)) * T_base_cam;
    const cv::Mat d16 = noisyDepthImage(ctx.scenario.world, T_wc, K, o, rng);
    if (core::Status st = writePng(dir / "depth" / (ts + ".png"), d16); !st.ok()) {
      return st;
    }
    depth_txt += ts + " depth/" + ts + ".png\n";
  }
  const std::string gt_txt = groundTruthText(ctx, rgb_st, depth_st, T_base_cam);
  const std::string cam = cameraYaml(K, T_base_cam);
  std::vector<Micros> extra(rgb_st);
  extra.insert(extra.end(), depth_st.begin(), depth_st.end());
  for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"rgb.txt", rgb_txt},
                                   {"depth.txt", depth_txt},
                                   {"accelerometer.txt", acc_txt},
                                   {"groundtruth.txt", gt_txt},
                                   {"camera.yaml", cam}}) {
    if (core::Status s = io::writeFileAtomic(dir / name, text); !s.ok()) {
      return s;
    }
  }
  if (core::Status s = writeGroundTruthTum(ctx, dir / "ground_truth.tum", T_base_cam, extra);
      !s.ok()) {
    return s;
  }
  char line[160];
  std::snprintf(line, sizeof(line),
                "tum_rgbd/: %zu colour + %zu depth frames (%dx%d, fx %.1f), groundtruth.txt",
                rgb_st.size(), depth_st.size(), K.width, K.height, K.fx);
  ctx.summary->push_back(line);
  return core::Status::Ok();
}

}  // namespace omnimapper::sim::detail
