// World: a static synthetic scene made of primitives with analytic ray
// intersection, used by every simulated range and image sensor.
//
// Frames and units: every coordinate is in the world frame (metres). For the
// built-in worlds the world frame is a local east-north-up frame (x east,
// y north, z up) whose origin is SimConfig::gps origin (see simulator.h).
//
// Primitives (all exact, closed-form intersections; no tessellation):
//  * Plane     infinite plane n . p = offset (floor, ceiling, sloped ground);
//  * Wall      vertical rectangle over the 2D segment a-b between heights z0 and z1
//              (zero thickness, hit from both sides);
//  * Box       box with half extents, rotated about the vertical axis by yaw
//              (yaw 0 is axis-aligned);
//  * Cylinder  vertical cylinder (pillars, tree trunks) with its caps;
//  * point landmarks are listed but not hit by rays (they have no extent).
//
// Thread-safety: a World is immutable after construction; raycast() is const
// and may be called from any number of threads.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace omnimapper::sim {

/// Surface appearance, used by the camera (colour, texture) and the lidars (intensity).
struct Material {
  Eigen::Vector3d albedo{0.7, 0.7, 0.7};  ///< linear RGB reflectance, each in [0, 1]
  double reflectivity = 0.5;              ///< lidar reflectivity in [0, 1]
  double texture_period = 0.5;            ///< metres per texture cell (> 0)
  double texture_contrast = 0.3;          ///< amplitude of the procedural texture, [0, 1]
};

struct Plane {
  Eigen::Vector3d normal{0.0, 0.0, 1.0};  ///< unit normal
  double offset = 0.0;                    ///< n . p = offset on the plane
  int material = 0;
};

struct Wall {
  Eigen::Vector2d a{0.0, 0.0};
  Eigen::Vector2d b{1.0, 0.0};
  double z0 = 0.0;  ///< bottom height (m)
  double z1 = 2.8;  ///< top height (m), > z0
  int material = 0;
};

struct Box {
  Eigen::Vector3d center{0.0, 0.0, 0.0};
  Eigen::Vector3d half_extents{0.5, 0.5, 0.5};  ///< in the box frame, all > 0
  double yaw = 0.0;                             ///< rotation about world z (rad)
  int material = 0;
};

struct Cylinder {
  Eigen::Vector2d center{0.0, 0.0};
  double radius = 0.2;
  double z0 = 0.0;
  double z1 = 2.8;
  int material = 0;
};

struct Landmark {
  int id = 0;
  Eigen::Vector3d position{0.0, 0.0, 0.0};
};

/// The first surface a ray meets.
struct Hit {
  double range = 0.0;      ///< distance from the ray origin along the unit direction (m)
  Eigen::Vector3d point;   ///< world point of the hit
  Eigen::Vector3d normal;  ///< unit surface normal, facing the ray origin
  int material = 0;        ///< index into World::materials()
};

class World {
 public:
  World() = default;
  explicit World(std::string name) : name_(std::move(name)) {}

  const std::string& name() const { return name_; }

  /// addMaterial() returns the new material's index. Every material index a
  /// primitive uses must exist when raycast() is called (not checked).
  int addMaterial(const Material& m);
  void addPlane(const Plane& p) { planes_.push_back(p); }
  void addWall(const Wall& w) { walls_.push_back(w); }
  void addBox(const Box& b) { boxes_.push_back(b); }
  void addCylinder(const Cylinder& c) { cylinders_.push_back(c); }
  void addLandmark(const Landmark& l) { landmarks_.push_back(l); }

  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Plane>& planes() const { return planes_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Cylinder>& cylinders() const { return cylinders_; }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }

  /// The nearest hit with range in (min_range, max_range], or nullopt.
  /// `direction` must be a unit vector.
  std::optional<Hit> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                             double max_range, double min_range = 1e-9) const;

  /// Height of the lowest Plane with an upward normal at (x, y), i.e. the
  /// ground; 0 when the world has no such plane.
  double groundHeight(double x, double y) const;

 private:
  std::string name_;
  std::vector<Material> materials_;
  std::vector<Plane> planes_;
  std::vector<Wall> walls_;
  std::vector<Box> boxes_;
  std::vector<Cylinder> cylinders_;
  std::vector<Landmark> landmarks_;
};

/// Single-primitive intersections (exposed for tests): the ray parameter t > t_min
/// of the nearest intersection with t <= t_max, and the outward normal.
std::optional<double> intersectPlane(const Plane& p, const Eigen::Vector3d& o,
                                     const Eigen::Vector3d& d, double t_min, double t_max,
                                     Eigen::Vector3d* normal);
std::optional<double> intersectWall(const Wall& w, const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d, double t_min, double t_max,
                                    Eigen::Vector3d* normal);
std::optional<double> intersectBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                   double t_min, double t_max, Eigen::Vector3d* normal);
std::optional<double> intersectCylinder(const Cylinder& c, const Eigen::Vector3d& o,
                                        const Eigen::Vector3d& d, double t_min, double t_max,
                                        Eigen::Vector3d* normal);

}  // namespace omnimapper::sim
