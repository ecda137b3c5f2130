#include "omnimapper/io/carmen_log.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "carmen_fields.h"
#include "field_views.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::io {

using core::Result;
using core::Status;

namespace {

bool parseDouble(std::string_view token, double* out) {
  const std::string s(token);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return false;
  *out = v;
  return true;
}

// A reading or remission count: a whole number in [0, 100000].
bool parseCount(std::string_view token, std::size_t* out) {
  const std::string s(token);
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || v < 0 || v > 100000) return false;
  *out = static_cast<std::size_t>(v);
  return true;
}

// Numbers f[at .. at+n) into out; `names` label them in errors.
Status numbers(const std::vector<std::string_view>& f, std::size_t at, std::size_t n, double* out,
               const std::string& where, const char* what) {
  for (std::size_t k = 0; k < n; ++k) {
    if (!parseDouble(f[at + k], &out[k]) || !std::isfinite(out[k])) {
      return Status::Error(where + std::string(f[0]) + " " + what + " field " +
                           std::to_string(k + 1) + " is '" + std::string(f[at + k]) +
                           "', expected a finite number");
    }
  }
  return Status::Ok();
}

// Ranges are allowed to be +inf/nan in files written by other tools: they are
// "no return", which LaserScan::valid already treats as invalid.
Status ranges(const std::vector<std::string_view>& f, std::size_t at, std::size_t n,
              std::vector<float>* out, const std::string& where) {
  out->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    double v = 0.0;
    if (!parseDouble(f[at + k], &v)) {
      return Status::Error(where + std::string(f[0]) + " reading " + std::to_string(k + 1) +
                           " is '" + std::string(f[at + k]) + "', expected a range in metres");
    }
    (*out)[k] = static_cast<float>(v);
  }
  return Status::Ok();
}

Status stamps(const std::vector<std::string_view>& f, CarmenMessage* m, const std::string& where) {
  const std::size_t n = f.size();
  m->ipc_timestamp = std::string(f[n - 3]);
  m->hostname = std::string(f[n - 2]);
  m->logger_timestamp = std::string(f[n - 1]);
  auto t = parseSecondsExact(m->logger_timestamp);
  if (!t.ok()) {
    return Status::Error(where + m->tag + " logger_timestamp is '" + m->logger_timestamp +
                         "', expected a time in seconds");
  }
  m->stamp = *t;
  auto ipc = parseSecondsExact(m->ipc_timestamp);
  if (!ipc.ok()) {
    return Status::Error(where + m->tag + " ipc_timestamp is '" + m->ipc_timestamp +
                         "', expected a time in seconds");
  }
  m->ipc_stamp = *ipc;
  return Status::Ok();
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string poseText(const core::Pose2& p) {
  return num(p.x()) + " " + num(p.y()) + " " + num(p.theta());
}

// The part ROBOTLASER1 and RAWLASER1..4 share: tag, laser type, start angle,
// field of view, resolution, max range, accuracy, remission mode, the ranges
// and the remissions. ROBOTLASER1 goes on with its poses and tail fields.
std::string beamRecord(const CarmenMessage& m, const std::string& tag) {
  const auto extra = [&](std::size_t i) {
    return i < m.robotlaser_extra.size() ? m.robotlaser_extra[i] : std::string("0");
  };
  const std::size_t n = m.scan.ranges.size();
  std::string out = tag + " " + extra(0) + " " + num(m.scan.start_angle) + " " +
                    num(m.scan.angle_increment * static_cast<double>(n > 1 ? n - 1 : 1)) + " " +
                    num(m.scan.angle_increment) + " " + num(m.scan.max_range) + " " + extra(1) +
                    " " + extra(2) + " " + std::to_string(n);
  for (float r : m.scan.ranges) out += " " + num(r);
  out += " " + std::to_string(m.remissions.size());
  for (const std::string& e : m.remissions) out += " " + e;
  return out;
}

}  // namespace

double CarmenLaserGeometry::incrementFor(std::size_t beams) const {
  if (angle_increment_rad > 0.0) return angle_increment_rad;
  if (beams < 2) return fov_rad;
  return beams % 2 == 1 ? fov_rad / static_cast<double>(beams - 1)
                        : fov_rad / static_cast<double>(beams);
}

bool isCarmenComment(std::string_view line) {
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') continue;
    return c == '#';
  }
  return true;
}

namespace {

// The line as read, without its line end.
std::string verbatim(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  return std::string(line);
}

// ODOM: the pose, the velocities and the stamps.
Status parseOdom(const std::vector<std::string_view>& f, CarmenMessage* m_out,
                 const std::string& where) {
  CarmenMessage& m = *m_out;
  // ODOM x y theta tv rv accel ipc host logger
  if (f.size() != 10) {
    return Status::Error(where +
                         "ODOM expects 9 fields (x y theta tv rv accel ipc_timestamp hostname "
                         "logger_timestamp), found " +
                         std::to_string(f.size() - 1));
  }
  double v[6];
  if (Status s = numbers(f, 1, 6, v, where, "pose/velocity"); !s) return s;
  m.type = CarmenMessage::Type::kOdom;
  m.odom = core::Pose2(v[0], v[1], v[2]);
  m.tv = v[3];
  m.rv = v[4];
  m.accel = v[5];
  return stamps(f, &m, where);
}

// The laser and odometry poses v = (x y theta odom_x odom_y odom_theta), also
// copied into the scan.
void setPoses(const double v[6], CarmenMessage* m) {
  m->laser_pose = core::Pose2(v[0], v[1], v[2]);
  m->odom = core::Pose2(v[3], v[4], v[5]);
  m->scan.laser_pose = m->laser_pose;
  m->scan.odometry_pose = m->odom;
}

// The laser part ROBOTLASER1 and RAWLASERn share: the parameters f[1..7]
// (laser_type start_angle fov angular_resolution max_range accuracy
// remission_mode), n readings from f[9], r remissions from f[10 + n]. The beam
// geometry is the message's own; 0 falls back to `geometry`.
Status parseOwnGeometryLaser(const std::vector<std::string_view>& f, std::size_t n, std::size_t r,
                             const CarmenLaserGeometry& geometry, CarmenMessage* m,
                             const std::string& where) {
  double g[4];  // start_angle fov angular_resolution max_range
  if (Status s = numbers(f, 2, 4, g, where, "laser parameter"); !s) return s;
  m->robotlaser_extra = {std::string(f[1]), std::string(f[6]), std::string(f[7])};
  if (Status s = ranges(f, 9, n, &m->scan.ranges, where); !s) return s;
  for (std::size_t k = 0; k < r; ++k) m->remissions.emplace_back(f[10 + n + k]);
  m->scan.start_angle = g[0];
  m->scan.angle_increment = g[2] > 0.0 ? g[2] : geometry.incrementFor(n);
  m->scan.max_range = g[3] > 0.0 ? g[3] : geometry.max_range_m;
  m->scan.min_range = geometry.min_range_m;
  return Status::Ok();
}

// FLASER / RLASER: ranges, laser and odometry poses; the beam geometry is `geometry`'s.
Status parseFrontOrRearLaser(const std::vector<std::string_view>& f,
                             const CarmenLaserGeometry& geometry, CarmenMessage* m_out,
                             const std::string& where) {
  CarmenMessage& m = *m_out;
  std::size_t n = 0;
  if (Status s = detail::carmenFrontLaserCount(f, where, &n); !s) return s;
  m.type = m.tag == "FLASER" ? CarmenMessage::Type::kFrontLaser : CarmenMessage::Type::kRearLaser;
  if (Status s = ranges(f, 2, n, &m.scan.ranges, where); !s) return s;
  double v[6];
  if (Status s = numbers(f, 2 + n, 6, v, where, "pose"); !s) return s;
  setPoses(v, &m);
  m.scan.start_angle = geometry.start_angle_rad;
  m.scan.angle_increment = geometry.incrementFor(n);
  m.scan.max_range = geometry.max_range_m;
  m.scan.min_range = geometry.min_range_m;
  return stamps(f, &m, where);
}

// ROBOTLASER1: its own beam geometry (0 falls back to `geometry`), ranges, remissions,
// poses and the tail kept verbatim.
Status parseRobotLaser(const std::vector<std::string_view>& f, const CarmenLaserGeometry& geometry,
                       CarmenMessage* m_out, const std::string& where) {
  CarmenMessage& m = *m_out;
  // Then laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv
  // forward_safety side_safety turn_axis ipc_timestamp hostname logger_timestamp.
  std::size_t n = 0, r = 0;
  if (Status s = detail::carmenOwnGeometryCounts(f, 11 + 3, where, "", "", &n, &r); !s) return s;
  m.type = CarmenMessage::Type::kRobotLaser;
  if (Status s = parseOwnGeometryLaser(f, n, r, geometry, &m, where); !s) return s;
  double v[6];
  if (Status s = numbers(f, 10 + n + r, 6, v, where, "pose"); !s) return s;
  for (std::size_t k = 0; k < 5; ++k) m.robotlaser_tail.emplace_back(f[16 + n + r + k]);
  setPoses(v, &m);
  return stamps(f, &m, where);
}

// RAWLASERn: ROBOTLASER1's laser part without any pose (CARMEN's
// carmen_laser_laser_message); the beam geometry is its own (0 falls back to `geometry`).
Status parseRawLaser(const std::vector<std::string_view>& f, const CarmenLaserGeometry& geometry,
                     CarmenMessage* m_out, const std::string& where) {
  CarmenMessage& m = *m_out;
  std::size_t n = 0, r = 0;
  if (Status s = detail::carmenOwnGeometryCounts(
          f, 3, where,
          " (laser_type start_angle fov angular_resolution max_range accuracy remission_mode)",
          " (... remissions ipc_timestamp hostname logger_timestamp)", &n, &r);
      !s)
    return s;
  m.type = CarmenMessage::Type::kRawLaser;
  m.raw_laser_id = m.tag.back() - '0';
  if (Status s = parseOwnGeometryLaser(f, n, r, geometry, &m, where); !s) return s;
  return stamps(f, &m, where);
}

bool isRawLaserTag(const std::string& tag) {
  return tag.size() == 9 && tag.compare(0, 8, "RAWLASER") == 0 && tag[8] >= '1' && tag[8] <= '4';
}

// PARAM: the name and value; the line is kept verbatim for writing it back.
Status parseParam(const std::vector<std::string_view>& f, std::string_view line,
                  CarmenMessage* m_out, const std::string& where) {
  CarmenMessage& m = *m_out;
  // PARAM name value, then usually ipc_timestamp hostname logger_timestamp;
  // older logs write other tails ("nohost 0"), kept verbatim.
  if (f.size() < 3) {
    return Status::Error(where + "PARAM expects a name and a value");
  }
  m.type = CarmenMessage::Type::kParam;
  m.param_name = std::string(f[1]);
  m.param_value = std::string(f[2]);
  m.raw = verbatim(line);
  if (f.size() == 6) {
    // Stamps of PARAM lines are informative only; a bad one is not fatal.
    m.ipc_timestamp = std::string(f[3]);
    m.hostname = std::string(f[4]);
    m.logger_timestamp = std::string(f[5]);
    auto t = parseSecondsExact(m.logger_timestamp);
    if (t.ok()) m.stamp = *t;
    auto ipc = parseSecondsExact(m.ipc_timestamp);
    if (ipc.ok()) m.ipc_stamp = *ipc;
  }
  return Status::Ok();
}

}  // namespace

namespace detail {

Status carmenFrontLaserCount(const std::vector<std::string_view>& f, const std::string& where,
                             std::size_t* n) {
  const std::string tag(f[0]);
  if (f.size() < 2 || !parseCount(f[1], n)) {
    return Status::Error(where + tag + " expects the number of readings after the tag");
  }
  const std::size_t expected = 2 + *n + 6 + 3;
  if (f.size() != expected) {
    return Status::Error(where + tag + " with " + std::to_string(*n) + " readings expects " +
                         std::to_string(expected) +
                         " fields (tag n r_1..r_n x y theta odom_x odom_y odom_theta "
                         "ipc_timestamp hostname logger_timestamp), found " +
                         std::to_string(f.size()));
  }
  return Status::Ok();
}

Status carmenOwnGeometryCounts(const std::vector<std::string_view>& f, std::size_t tail,
                               const std::string& where, const char* params_hint,
                               const char* fields_hint, std::size_t* n, std::size_t* r) {
  const std::string tag(f[0]);
  if (f.size() < 10 || !parseCount(f[8], n) || f.size() < 10 + *n || !parseCount(f[9 + *n], r)) {
    return Status::Error(where + tag + " expects 7 laser parameters" + params_hint +
                         ", the reading count and readings, then the remission count");
  }
  const std::size_t expected = 10 + *n + *r + tail;
  if (f.size() != expected) {
    return Status::Error(where + tag + " with " + std::to_string(*n) + " readings and " +
                         std::to_string(*r) + " remissions expects " + std::to_string(expected) +
                         " fields" + fields_hint + ", found " + std::to_string(f.size()));
  }
  return Status::Ok();
}

}  // namespace detail

Result<CarmenMessage> parseCarmenLine(std::string_view line, const CarmenLaserGeometry& geometry,
                                      const std::string& where) {
  const std::vector<std::string_view> f = detail::blankFieldViews(line);
  if (f.empty()) return Status::Error(where + "empty line");
  CarmenMessage m;
  m.tag = std::string(f[0]);
  Status parsed = Status::Ok();
  if (m.tag == "ODOM") {
    parsed = parseOdom(f, &m, where);
  } else if (m.tag == "FLASER" || m.tag == "RLASER") {
    parsed = parseFrontOrRearLaser(f, geometry, &m, where);
  } else if (m.tag == "ROBOTLASER1") {
    parsed = parseRobotLaser(f, geometry, &m, where);
  } else if (isRawLaserTag(m.tag)) {
    parsed = parseRawLaser(f, geometry, &m, where);
  } else if (m.tag == "PARAM") {
    parsed = parseParam(f, line, &m, where);
  } else {
    m.type = CarmenMessage::Type::kOther;
    m.raw = verbatim(line);
  }
  if (!parsed) return parsed;
  return m;
}

std::string formatCarmenLine(const CarmenMessage& m) {
  const std::string tail = " " + m.ipc_timestamp + " " + m.hostname + " " + m.logger_timestamp;
  std::string out;
  switch (m.type) {
    case CarmenMessage::Type::kOdom:
      return "ODOM " + poseText(m.odom) + " " + num(m.tv) + " " + num(m.rv) + " " + num(m.accel) +
             tail;
    case CarmenMessage::Type::kFrontLaser:
    case CarmenMessage::Type::kRearLaser:
      out = m.tag + " " + std::to_string(m.scan.ranges.size());
      for (float r : m.scan.ranges) out += " " + num(r);
      return out + " " + poseText(m.laser_pose) + " " + poseText(m.odom) + tail;
    case CarmenMessage::Type::kRobotLaser: {
      out = beamRecord(m, "ROBOTLASER1") + " " + poseText(m.laser_pose) + " " + poseText(m.odom);
      for (std::size_t k = 0; k < 5; ++k) {
        out += " " + (k < m.robotlaser_tail.size() ? m.robotlaser_tail[k] : std::string("0"));
      }
      return out + tail;
    }
    case CarmenMessage::Type::kRawLaser:
      return beamRecord(m, m.tag) + tail;
    case CarmenMessage::Type::kParam:
      if (!m.raw.empty()) return m.raw;
      out = "PARAM " + m.param_name + " " + m.param_value;
      if (!m.logger_timestamp.empty()) out += tail;
      return out;
    case CarmenMessage::Type::kOther:
      return m.raw;
  }
  return m.raw;
}

}  // namespace omnimapper::io
