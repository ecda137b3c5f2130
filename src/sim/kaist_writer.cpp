// KAIST Urban layout (kaist/), as described in ../shared/data/kaist/FORMAT.md:
// sensor_data/{data_stamp,encoder,xsens_imu,gps,vrs_gps,VLP_left_stamp}.csv,
// sensor_data/VLP_left/<stamp>.bin, calibration/{EncoderParameter,
// Vehicle2LeftVLP}.txt, global_pose.csv and ground_truth.tum.
//
// Global frame: the real global_pose.csv is in UTM. Here the world is a local
// ENU frame, and global_pose.csv / vrs_gps.csv x,y are that ENU position plus
// the UTM zone 52N coordinates of the world origin: a translated ENU frame,
// not a true Transverse Mercator grid (the two differ by the grid
// convergence, about -1 deg at 127.36 E, and the scale 0.9996). Latitude,
// longitude and altitude are exact (core::LocalEnu).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <tuple>
#include <utility>

#include "omnimapper/core/math/geodetic.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/sim/sensor_models.h"
#include "sim_context.h"

namespace omnimapper::sim::detail {

namespace {

// UTM easting/northing of a WGS84 point in its zone, by the Krueger n-series
// to third order (Karney, "Transverse Mercator with an accuracy of a few
// nanometers", J. Geodesy 2011, eqs. 7-11, 35); sub-millimetre in the zone.
Eigen::Vector2d utm(double lat_deg, double lon_deg, int* zone_out) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, k0 = 0.9996;
  const int zone = static_cast<int>(std::floor((lon_deg + 180.0) / 6.0)) + 1;
  const double lon0 = (-183.0 + 6.0 * zone) * M_PI / 180.0;
  const double n = f / (2.0 - f);
  const double A = a / (1.0 + n) * (1.0 + n * n / 4.0 + n * n * n * n / 64.0);
  const double alpha[3] = {n / 2 - 2 * n * n / 3 + 5 * n * n * n / 16,
                           13 * n * n / 48 - 3 * n * n * n / 5, 61 * n * n * n / 240};
  const double phi = lat_deg * M_PI / 180.0, dl = lon_deg * M_PI / 180.0 - lon0;
  const double e = 2.0 * std::sqrt(n) / (1.0 + n);
  const double t = std::sinh(std::atanh(std::sin(phi)) - e * std::atanh(e * std::sin(phi)));
  const double xi = std::atan2(t, std::cos(dl));
  const double eta = std::atanh(std::sin(dl) / std::sqrt(1.0 + t * t));
  double E = eta, N = xi;
  for (int j = 1; j <= 3; ++j) {
    E += alpha[j - 1] * std::cos(2 * j * xi) * std::sinh(2 * j * eta);
    N += alpha[j - 1] * std::sin(2 * j * xi) * std::cosh(2 * j * eta);
  }
  if (zone_out) {
    *zone_out = zone;
  }
  return Eigen::Vector2d(500000.0 + k0 * A * E, (lat_deg < 0 ? 10000000.0 : 0.0) + k0 * A * N);
}

std::string rotationLine(const Eigen::Matrix3d& R) {
  std::string s = "R:";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      appendf(&s, " %.9f", R(r, c));
    }
  }
  return s + "\n";
}

// What the sensor files add to the shared outputs: data_stamp.csv events
// (stamp, order of the sensor, token), the stamps ground_truth.tum must
// cover, and the summary line.
struct KaistIndex {
  std::vector<std::tuple<Micros, int, std::string>> events;
  std::vector<Micros> sensor_stamps;
  std::string summary = "kaist/:";
  void event(Micros s, int order, const char* token) {
    events.emplace_back(s, order, token);
    sensor_stamps.push_back(s);
  }
};

// The state the per-file writers of writeKaist share.
struct KaistWriter {
  KaistWriter(const SimContext& context, const std::filesystem::path& folder)
      : ctx(context),
        c(context.cfg),
        dir(folder),
        data(dir / "sensor_data"),
        enu(core::Geodetic{c.gps.origin_latitude_deg, c.gps.origin_longitude_deg,
                           c.gps.origin_altitude}),
        utm0(utm(c.gps.origin_latitude_deg, c.gps.origin_longitude_deg, &zone)) {}

  core::Status write();

  core::Status writeCalibration();
  core::Status writeEncoders();
  core::Status writeImu();
  core::Status writeGps();
  core::Status writeLidar();
  core::Status writeDataStamps();
  core::Status writeGlobalPose();
  /// Writes sensor_data/`name` and lists it with its `rows` in the summary.
  core::Status writeSensorCsv(const std::string& name, const std::string& text, std::size_t rows);

  const SimContext& ctx;
  const SimConfig& c;
  const std::filesystem::path dir;
  const std::filesystem::path data;  ///< dir/sensor_data
  const core::LocalEnu enu;          ///< the world frame at the configured origin
  int zone = 0;                      ///< UTM zone of the origin
  const Eigen::Vector2d utm0;        ///< UTM easting, northing of the origin
  KaistIndex index;
};

core::Status KaistWriter::writeCalibration() {
  // Calibration files (always written; readers look for them).
  std::string enc_par = "Encoder calibration parameters (omnimapper simulate, synthetic)\n";
  appendf(&enc_par, "Encoder resolution: %d\n", c.encoder.resolution);
  appendf(&enc_par, "Encoder left wheel diameter: %.6f\n", c.encoder.left_diameter);
  appendf(&enc_par, "Encoder right wheel diameter: %.6f\n", c.encoder.right_diameter);
  appendf(&enc_par, "Encoder wheel base: %.6f\n", c.encoder.wheel_base);
  if (core::Status s = io::writeFileAtomic(dir / "calibration" / "EncoderParameter.txt", enc_par);
      !s.ok()) {
    return s;
  }
  const core::Pose3 T_base_lidar = lidarMount(c.lidar3d);
  std::string vlp = "Vehicle2LeftVLP extrinsic calibration (omnimapper simulate, synthetic)\n";
  vlp += "RPY [deg] roll pitch yaw, R row-major 3x3, T [m]: p_vehicle = R * p_sensor + T\n";
  appendf(&vlp, "RPY: %.6f %.6f %.6f\n", c.lidar3d.mount_roll_deg, c.lidar3d.mount_pitch_deg,
          c.lidar3d.mount_yaw_deg);
  vlp += rotationLine(T_base_lidar.rotationMatrix());
  appendf(&vlp, "T: %.6f %.6f %.6f\n", T_base_lidar.translation().x(),
          T_base_lidar.translation().y(), T_base_lidar.translation().z());
  if (core::Status s = io::writeFileAtomic(dir / "calibration" / "Vehicle2LeftVLP.txt", vlp);
      !s.ok()) {
    return s;
  }
  return core::Status::Ok();
}

core::Status KaistWriter::writeSensorCsv(const std::string& name, const std::string& text,
                                         std::size_t rows) {
  if (core::Status s = io::writeFileAtomic(data / name, text); !s.ok()) {
    return s;
  }
  index.summary += " " + name + " (" + std::to_string(rows) + ")";
  return core::Status::Ok();
}

core::Status KaistWriter::writeEncoders() {
  // Encoders: the noisy odometry steps split onto the wheels with the
  // calibrated wheel base, accumulated and quantised to whole ticks.
  const std::vector<Micros> st = ctx.stamps(c.encoder.rate_hz);
  Rng rng(c.seed, "kaist.encoder");
  const auto od = simulateOdometry(ctx.gt, c.odometry, ctx.times(st), &rng);
  const double per_tick_l = M_PI * c.encoder.left_diameter / c.encoder.resolution;
  const double per_tick_r = M_PI * c.encoder.right_diameter / c.encoder.resolution;
  double cum_l = 0.0, cum_r = 0.0;
  std::string out;
  for (std::size_t k = 0; k < st.size(); ++k) {
    cum_l += od[k].step_distance - 0.5 * c.encoder.wheel_base * od[k].step_yaw;
    cum_r += od[k].step_distance + 0.5 * c.encoder.wheel_base * od[k].step_yaw;
    appendf(&out, "%lld,%lld,%lld\n", static_cast<long long>(ctx.unixNanos(st[k])),
            static_cast<long long>(std::llround(cum_l / per_tick_l)),
            static_cast<long long>(std::llround(cum_r / per_tick_r)));
    index.event(st[k], 0, "encoder");
  }
  return writeSensorCsv("encoder.csv", out, st.size());
}

core::Status KaistWriter::writeImu() {
  const ImuOptions& o = c.imu;
  const std::vector<Micros> st = ctx.stamps(o.rate_hz);
  Rng rng(c.seed, "kaist.imu");
  const Eigen::Vector3d bg(o.gyro_bias_x, o.gyro_bias_y, o.gyro_bias_z);
  const Eigen::Vector3d ba(o.accel_bias_x, o.accel_bias_y, o.accel_bias_z);
  // Earth's field near Daejeon: inclination about 53 deg (normalised, ENU).
  const Eigen::Vector3d mag_world(0.0, 0.6, -0.8);
  std::string out;
  for (Micros s : st) {
    const double t = ctx.seconds(s);
    const core::Pose3 T = ctx.gt.pose(t);
    const Kinematics kin = ctx.gt.kinematics(t);
    Eigen::Vector3d n_g, n_a, n_o, n_m;
    for (int i = 0; i < 3; ++i) {
      n_g[i] = rng.normal(o.gyro_sigma);
    }
    for (int i = 0; i < 3; ++i) {
      n_a[i] = rng.normal(o.accel_sigma);
    }
    for (int i = 0; i < 3; ++i) {
      n_o[i] = rng.normal(o.orientation_sigma);
    }
    for (int i = 0; i < 3; ++i) {
      n_m[i] = rng.normal(o.mag_sigma);
    }
    const Eigen::Vector3d gyro = kin.angular_velocity + bg + n_g;
    const Eigen::Vector3d acc = kin.specific_force + ba + n_a;
    const Eigen::Quaterniond q = (T.rotation() * core::expQuaternion(n_o)).normalized();
    const Eigen::Vector3d mag = T.rotation().conjugate() * mag_world + n_m;
    // ZYX Euler angles of the reported orientation (radians).
    const double roll =
        std::atan2(2 * (q.w() * q.x() + q.y() * q.z()), 1 - 2 * (q.x() * q.x() + q.y() * q.y()));
    const double pitch = std::asin(std::clamp(2 * (q.w() * q.y() - q.z() * q.x()), -1.0, 1.0));
    const double yaw =
        std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
    appendf(
        &out,
        "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n",
        static_cast<long long>(ctx.unixNanos(s)), q.x(), q.y(), q.z(), q.w(), roll, pitch, yaw,
        gyro.x(), gyro.y(), gyro.z(), acc.x(), acc.y(), acc.z(), mag.x(), mag.y(), mag.z());
    index.event(s, 1, "imu");
  }
  return writeSensorCsv("xsens_imu.csv", out, st.size());
}

core::Status KaistWriter::writeGps() {
  // The antenna is at the vehicle origin; white noise per fix in ENU.
  const GpsOptions& o = c.gps;
  const std::vector<Micros> st = ctx.stamps(o.rate_hz);
  Rng rng(c.seed, "kaist.gps");
  std::string out;
  for (Micros s : st) {
    Eigen::Vector3d p = ctx.gt.pose(ctx.seconds(s)).translation();
    p.x() += rng.normal(o.horizontal_sigma);
    p.y() += rng.normal(o.horizontal_sigma);
    p.z() += rng.normal(o.vertical_sigma);
    const core::Geodetic g = enu.toGeodetic(p);
    const double h2 = o.horizontal_sigma * o.horizontal_sigma,
                 v2 = o.vertical_sigma * o.vertical_sigma;
    appendf(&out, "%lld,%.9f,%.9f,%.4f,%.6f,0,0,0,%.6f,0,0,0,%.6f\n",
            static_cast<long long>(ctx.unixNanos(s)), g.latitude_deg, g.longitude_deg,
            g.altitude_m, h2, h2, v2);
    index.event(s, 2, "gps");
  }
  if (core::Status s = writeSensorCsv("gps.csv", out, st.size()); !s.ok()) {
    return s;
  }
  const std::vector<Micros> sv = ctx.stamps(o.vrs_rate_hz);
  Rng vrng(c.seed, "kaist.vrs");
  std::string vrs;
  for (Micros s : sv) {
    const double t = ctx.seconds(s);
    Eigen::Vector3d p = ctx.gt.pose(t).translation();
    p.x() += vrng.normal(o.vrs_horizontal_sigma);
    p.y() += vrng.normal(o.vrs_horizontal_sigma);
    p.z() += vrng.normal(o.vrs_vertical_sigma);
    const core::Geodetic g = enu.toGeodetic(p);
    const Eigen::Vector3d fwd = ctx.gt.pose(t).rotationMatrix().col(0);
    double heading = std::atan2(fwd.x(), fwd.y()) * 180.0 / M_PI;  // clockwise from north
    if (heading < 0) {
      heading += 360.0;
    }
    const double speed = ctx.gt.kinematics(t).speed;
    appendf(&vrs, "%lld,%.9f,%.9f,%.4f,%.4f,%.4f,4,14,0.6,%.4f,%.4f,%.4f,1,%.3f,%.4f,%.4f,D\n",
            static_cast<long long>(ctx.unixNanos(s)), g.latitude_deg, g.longitude_deg,
            utm0.x() + p.x(), utm0.y() + p.y(), g.altitude_m, o.vrs_horizontal_sigma,
            o.vrs_horizontal_sigma, o.vrs_vertical_sigma, heading, speed * 3600.0 / 1852.0,
            speed * 3.6);
    index.event(s, 3, "vrs");
  }
  return writeSensorCsv("vrs_gps.csv", vrs, sv.size());
}

core::Status KaistWriter::writeLidar() {
  if (core::Status s = makeDirs(data / "VLP_left"); !s.ok()) {
    return s;
  }
  std::string stamps_csv;
  for (std::size_t i = 0; i < ctx.lidar_stamps.size(); ++i) {
    const Micros s = ctx.lidar_stamps[i];
    const std::string ns = std::to_string(ctx.unixNanos(s));
    const auto& pts = ctx.lidar_scans[i];
    // float32 little-endian x y z intensity, KITTI-style (x86 is little-endian).
    std::string bin(pts.size() * sizeof(LidarPoint), '\0');
    static_assert(sizeof(LidarPoint) == 16, "packed x y z intensity");
    if (!pts.empty()) {
      std::memcpy(bin.data(), pts.data(), bin.size());
    }
    if (core::Status st = io::writeFileAtomic(data / "VLP_left" / (ns + ".bin"), bin); !st.ok()) {
      return st;
    }
    stamps_csv += ns + "\n";
    index.event(s, 4, "velodyne_left");
  }
  if (core::Status s = io::writeFileAtomic(data / "VLP_left_stamp.csv", stamps_csv); !s.ok()) {
    return s;
  }
  index.summary += " VLP_left (" + std::to_string(ctx.lidar_stamps.size()) + " scans)";
  return core::Status::Ok();
}

core::Status KaistWriter::writeDataStamps() {
  std::sort(index.events.begin(), index.events.end());
  std::string ds;
  for (const auto& [s, order, token] : index.events) {
    (void)order;
    appendf(&ds, "%lld,%s\n", static_cast<long long>(ctx.unixNanos(s)), token.c_str());
  }
  return io::writeFileAtomic(data / "data_stamp.csv", ds);
}

core::Status KaistWriter::writeGlobalPose() {
  // Ground truth: the vehicle pose in the translated ENU frame, 3x4 row-major.
  std::string gp;
  for (Micros s : ctx.stamps(c.time.gt_rate_hz)) {
    const core::Pose3 T = ctx.gt.pose(ctx.seconds(s));
    const Eigen::Matrix3d R = T.rotationMatrix();
    const Eigen::Vector3d p = T.translation() + Eigen::Vector3d(utm0.x(), utm0.y(), 0.0);
    appendf(&gp, "%lld", static_cast<long long>(ctx.unixNanos(s)));
    for (int r = 0; r < 3; ++r) {
      appendf(&gp, ",%.9f,%.9f,%.9f,%.6f", R(r, 0), R(r, 1), R(r, 2), p[r]);
    }
    gp += "\n";
  }
  return io::writeFileAtomic(dir / "global_pose.csv", gp);
}

core::Status KaistWriter::write() {
  for (const auto& d : {data, dir / "calibration"}) {
    if (core::Status s = makeDirs(d); !s.ok()) {
      return s;
    }
  }
  // Calibration files are always written (readers look for them); each sensor
  // file when its sensor is simulated.
  const std::pair<bool, core::Status (KaistWriter::*)()> steps[] = {
      {true, &KaistWriter::writeCalibration}, {c.has("odometry"), &KaistWriter::writeEncoders},
      {c.has("imu"), &KaistWriter::writeImu},  {c.has("gps"), &KaistWriter::writeGps},
      {c.has("lidar3d"), &KaistWriter::writeLidar}, {true, &KaistWriter::writeDataStamps},
      {true, &KaistWriter::writeGlobalPose}};
  for (const auto& [enabled, step] : steps) {
    if (!enabled) {
      continue;
    }
    if (core::Status s = (this->*step)(); !s.ok()) {
      return s;
    }
  }
  if (core::Status s =
          writeGroundTruthTum(ctx, dir / "ground_truth.tum", core::Pose3(), index.sensor_stamps);
      !s.ok()) {
    return s;
  }
  char z[64];
  std::snprintf(z, sizeof(z), "; global_pose.csv (UTM %dN offset %.1f, %.1f)", zone, utm0.x(),
                utm0.y());
  ctx.summary->push_back(index.summary + z + ", ground_truth.tum");
  return core::Status::Ok();
}

}  // namespace

core::Status writeKaist(const SimContext& ctx, const std::filesystem::path& dir) {
  return KaistWriter(ctx, dir).write();
}

}  // namespace omnimapper::sim::detail
