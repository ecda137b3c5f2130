// The built-in worlds. Layouts are fixed (they do not depend on the seed), so
// a world name alone identifies the geometry; only sensor noise is random.
// The loops were laid out so every door is crossed on a straight stretch at
// least 1.5 m from a corner, which keeps the pure-pursuit corner cut (about
// half the look-ahead) away from the door jambs.
#include "omnimapper/sim/scenario.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace omnimapper::sim {

namespace {

constexpr double kDoorHalf = 0.7;  // doors are 1.4 m wide
constexpr double kLintel = 2.1;    // door height

Material material(double r, double g, double b, double refl, double period, double contrast) {
  Material m;
  m.albedo = Eigen::Vector3d(r, g, b);
  m.reflectivity = refl;
  m.texture_period = period;
  m.texture_contrast = contrast;
  return m;
}

// A wall along x (y fixed) or along y (x fixed) from lo to hi with doors
// centred at `doors`; lintels close the openings above the door height.
void wallWithDoors(World* w, bool along_x, double fixed, double lo, double hi,
                   const std::vector<double>& doors, double height, int mat) {
  auto seg = [&](double s0, double s1, double z0, double z1) {
    Wall wall;
    wall.a = along_x ? Eigen::Vector2d(s0, fixed) : Eigen::Vector2d(fixed, s0);
    wall.b = along_x ? Eigen::Vector2d(s1, fixed) : Eigen::Vector2d(fixed, s1);
    wall.z0 = z0;
    wall.z1 = z1;
    wall.material = mat;
    w->addWall(wall);
  };
  double start = lo;
  int id = static_cast<int>(w->landmarks().size());
  for (double c : doors) {
    seg(start, c - kDoorHalf, 0.0, height);
    seg(c - kDoorHalf, c + kDoorHalf, kLintel, height);
    // The door jambs at handle height are the point landmarks.
    for (double s : {c - kDoorHalf, c + kDoorHalf}) {
      Landmark l;
      l.id = id++;
      l.position = along_x ? Eigen::Vector3d(s, fixed, 1.0) : Eigen::Vector3d(fixed, s, 1.0);
      w->addLandmark(l);
    }
    start = c + kDoorHalf;
  }
  seg(start, hi, 0.0, height);
}

void addBox(World* w, double x, double y, double hx, double hy, double height, double yaw, int mat,
            double base = 0.0) {
  Box b;
  b.center = Eigen::Vector3d(x, y, 0.5 * (base + height));
  b.half_extents = Eigen::Vector3d(hx, hy, 0.5 * (height - base));
  b.yaw = yaw;
  b.material = mat;
  w->addBox(b);
}

void addCylinder(World* w, double x, double y, double r, double z0, double z1, int mat) {
  Cylinder c;
  c.center = Eigen::Vector2d(x, y);
  c.radius = r;
  c.z0 = z0;
  c.z1 = z1;
  c.material = mat;
  w->addCylinder(c);
}

void addFloorAndCeiling(World* w, double height, int floor_mat, int ceiling_mat) {
  Plane floor;
  floor.material = floor_mat;
  w->addPlane(floor);
  Plane ceiling;
  ceiling.normal = Eigen::Vector3d(0.0, 0.0, -1.0);
  ceiling.offset = -height;
  ceiling.material = ceiling_mat;
  w->addPlane(ceiling);
}

// The x and y extent of a rectangular room.
struct Extent {
  double x0, x1, y0, y1;
};

// The shell both indoor scenarios start from: world `name` with its floor,
// ceiling and wall materials (the first three), the floor and ceiling planes
// `height` apart and four walls around `room`; the wall material's id in
// *wall_mat (when not null).
Scenario indoorShell(const char* name, const Material& floor, const Material& ceiling,
                     const Material& wall, double height, const Extent& room, int* wall_mat) {
  Scenario s;
  s.world = World(name);
  World& w = s.world;
  const int floor_mat = w.addMaterial(floor);
  const int ceiling_mat = w.addMaterial(ceiling);
  const int walls = w.addMaterial(wall);
  if (wall_mat != nullptr) *wall_mat = walls;
  addFloorAndCeiling(&w, height, floor_mat, ceiling_mat);
  wallWithDoors(&w, true, room.y0, room.x0, room.x1, {}, height, walls);
  wallWithDoors(&w, true, room.y1, room.x0, room.x1, {}, height, walls);
  wallWithDoors(&w, false, room.x0, room.y0, room.y1, {}, height, walls);
  wallWithDoors(&w, false, room.x1, room.y0, room.y1, {}, height, walls);
  return s;
}

Scenario office() {
  const double h = 2.8;
  int wall = 0;
  // Outer shell, 30 x 20 m.
  Scenario s =
      indoorShell("office", material(0.45, 0.40, 0.35, 0.3, 0.5, 0.35),
                  material(0.90, 0.90, 0.88, 0.6, 1.2, 0.10),
                  material(0.85, 0.80, 0.65, 0.7, 0.4, 0.25), h, {0.0, 30.0, 0.0, 20.0}, &wall);
  World& w = s.world;
  const int wood = w.addMaterial(material(0.60, 0.38, 0.20, 0.5, 0.15, 0.40));
  const int concrete = w.addMaterial(material(0.55, 0.55, 0.58, 0.4, 0.2, 0.30));
  // The corridor y in [8, 11]; rooms R1-R3 north of it, R4-R5 south.
  wallWithDoors(&w, true, 11.0, 0.0, 30.0, {4.6, 15.0, 25.0}, h, wall);
  wallWithDoors(&w, true, 8.0, 0.0, 30.0, {2.2, 12.0, 27.7}, h, wall);
  wallWithDoors(&w, false, 10.0, 11.0, 20.0, {15.7}, h, wall);
  wallWithDoors(&w, false, 20.0, 11.0, 20.0, {15.7}, h, wall);
  wallWithDoors(&w, false, 15.0, 0.0, 8.0, {3.7}, h, wall);
  // Furniture (desks 0.75 m, shelves 1.8 m), at least 1.5 m from the loop.
  addBox(&w, 2.0, 18.5, 0.8, 0.4, 0.75, 0.1, wood);
  addBox(&w, 7.5, 13.0, 0.6, 0.6, 0.75, 0.0, wood);
  addBox(&w, 8.0, 19.5, 1.2, 0.25, 1.8, 0.0, wood);
  addBox(&w, 15.0, 13.0, 1.0, 0.5, 0.75, 0.35, wood);
  addBox(&w, 13.0, 18.8, 0.9, 0.4, 0.75, 0.0, wood);
  addBox(&w, 28.0, 18.0, 0.8, 0.8, 1.0, 0.6, wood);
  addBox(&w, 28.0, 13.0, 0.5, 1.0, 0.75, 0.0, wood);
  addBox(&w, 22.0, 13.0, 0.6, 0.4, 0.75, -0.3, wood);
  addBox(&w, 7.0, 2.0, 1.5, 0.5, 0.75, 0.05, wood);
  addBox(&w, 7.0, 6.5, 0.8, 0.4, 0.75, 0.0, wood);
  addBox(&w, 13.8, 1.5, 0.5, 0.5, 1.2, 0.0, wood);
  addBox(&w, 22.0, 4.0, 2.0, 1.0, 0.75, 0.2, wood);
  addBox(&w, 27.0, 2.0, 0.6, 0.6, 1.8, 0.0, wood);
  addCylinder(&w, 17.5, 18.0, 0.25, 0.0, h, concrete);
  addCylinder(&w, 10.0, 2.5, 0.3, 0.0, h, concrete);
  addCylinder(&w, 8.0, 8.25, 0.2, 0.0, h, concrete);
  addCylinder(&w, 18.0, 10.75, 0.2, 0.0, h, concrete);
  s.waypoints = {{6.0, 9.5},  {25.0, 9.5}, {25.0, 15.7}, {4.6, 15.7}, {4.6, 9.5},
                 {12.0, 9.5}, {12.0, 4.5}, {2.2, 4.5},   {2.2, 9.5}};
  s.limits = MotionLimits{0.8, 0.35, 0.5, 1.0, 2.0, 0.6};
  return s;
}

Scenario corridor() {
  Scenario s =
      indoorShell("corridor", material(0.50, 0.50, 0.50, 0.3, 0.5, 0.20),
                  material(0.90, 0.90, 0.90, 0.6, 1.2, 0.05),
                  material(0.80, 0.80, 0.78, 0.7, 0.6, 0.10), 2.8, {0.0, 60.0, -1.2, 1.2}, nullptr);
  // A stadium: out along y = -0.6, a U-turn of radius 0.6 m, back along y = +0.6.
  const double r = 0.6;
  s.waypoints.push_back({5.0, -r});
  for (int k = 0; k <= 6; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 6.0;
    s.waypoints.push_back({57.0 + r * std::cos(a), r * std::sin(a)});
  }
  for (int k = 0; k <= 6; ++k) {
    const double a = M_PI / 2 + M_PI * k / 6.0;
    s.waypoints.push_back({3.0 + r * std::cos(a), r * std::sin(a)});
  }
  s.limits = MotionLimits{1.0, 0.35, 0.5, 1.0, 2.0, 0.5};
  return s;
}

// Vertical structure along the campus roads, so that a 3D lidar (a VLP-16
// sees only +-15 deg) constrains all six degrees of freedom everywhere on the
// loop, and no stretch of road looks like the next: lamp posts at irregular
// spacing, garden walls and fences of varied length, height and setback
// (some at an angle to the road), and parked cars / kiosks as boxes of varied
// size and yaw. The layout comes from a fixed generator seed, so it is the
// same for every simulation seed (only sensor noise depends on that).
template <class HeightAt>
void addRoadsideStructure(World* w, const Eigen::Vector2d (&corners)[4], const HeightAt& z_at,
                          int wall_mat, int pole_mat) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto range = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d a = corners[side], b = corners[(side + 1) % 4];
    const Eigen::Vector2d dir = (b - a).normalized();
    const Eigen::Vector2d left(-dir.y(), dir.x());
    const double len = (b - a).norm();
    // Lamp posts, alternating sides, 9-17 m apart, 5.5 m from the centre line.
    for (double t = 6.0; t < len - 6.0; t += range(9.0, 17.0)) {
      const double off = (u(rng) < 0.5 ? -1.0 : 1.0) * range(5.0, 6.0);
      const Eigen::Vector2d p = a + t * dir + off * left;
      const double zg = z_at(p.x(), p.y());
      addCylinder(w, p.x(), p.y(), 0.12, zg - 5.0, zg + range(4.0, 7.0), pole_mat);
    }
    // Walls and fences: segments of 4-15 m with gaps, 11-16 m out, on both sides,
    // kept 8 m from the corners so they never stand beside the crossing road.
    for (double sign : {-1.0, 1.0}) {
      for (double t = range(8.0, 14.0); t < len - 12.0;) {
        const double seg = std::min(range(4.0, 15.0), len - 8.0 - t);
        const double off = sign * range(11.0, 16.0);
        const double skew = range(-0.35, 0.35);  // rad from the road direction
        const Eigen::Vector2d d(std::cos(skew) * dir + std::sin(skew) * left);
        const Eigen::Vector2d p0 = a + t * dir + off * left;
        const Eigen::Vector2d p1 = p0 + seg * d;
        Wall wall;
        wall.a = p0;
        wall.b = p1;
        wall.z0 = std::min(z_at(p0.x(), p0.y()), z_at(p1.x(), p1.y())) - 5.0;
        wall.z1 = std::max(z_at(p0.x(), p0.y()), z_at(p1.x(), p1.y())) + range(1.2, 3.5);
        wall.material = wall_mat;
        w->addWall(wall);
        t += seg + range(2.0, 10.0);
      }
    }
    // Parked cars and kiosks: boxes 7-9 m from the centre line.
    for (double t = range(10.0, 20.0); t < len - 10.0; t += range(12.0, 30.0)) {
      const double off = (u(rng) < 0.5 ? -1.0 : 1.0) * range(7.0, 9.0);
      const Eigen::Vector2d p = a + t * dir + off * left;
      const double zg = z_at(p.x(), p.y());
      const double yaw = std::atan2(dir.y(), dir.x()) + range(-0.6, 0.6);
      addBox(w, p.x(), p.y(), range(1.0, 2.5), range(0.8, 1.2), zg + range(1.4, 2.6), yaw, wall_mat,
             zg - 5.0);
    }
  }
}

Scenario campus(const ScenarioOptions& o) {
  Scenario s;
  s.world = World("campus");
  s.outdoor = true;
  World& w = s.world;
  const int ground = w.addMaterial(material(0.35, 0.45, 0.25, 0.2, 1.0, 0.35));
  const int building = w.addMaterial(material(0.75, 0.70, 0.65, 0.6, 1.5, 0.30));
  const int glass = w.addMaterial(material(0.45, 0.55, 0.70, 0.3, 3.0, 0.40));
  const int bark = w.addMaterial(material(0.35, 0.25, 0.15, 0.4, 0.2, 0.30));
  const int leaves = w.addMaterial(material(0.20, 0.50, 0.20, 0.3, 0.4, 0.50));
  Plane g;
  g.normal = Eigen::Vector3d(-o.slope_x, -o.slope_y, 1.0).normalized();
  g.offset = 0.0;
  g.material = ground;
  w.addPlane(g);
  auto z_at = [&](double x, double y) { return o.slope_x * x + o.slope_y * y; };
  struct B {
    double x, y, hx, hy, height, yaw;
    int mat;
  };
  const B buildings[] = {{60, 55, 15, 10, 15, 0.0, building},  {110, 50, 12, 8, 20, 0.26, glass},
                         {150, 80, 10, 18, 12, 0.0, building}, {65, 100, 18, 8, 10, 0.0, building},
                         {115, 98, 10, 8, 25, -0.17, glass},   {100, 8, 30, 4, 8, 0.0, building},
                         {192, 75, 4, 25, 10, 0.0, building},  {100, 142, 35, 4, 12, 0.0, glass},
                         {8, 75, 4, 20, 9, 0.0, building}};
  int lid = 0;
  for (const B& b : buildings) {
    // Foundations go 5 m below the lowest ground so the slope never shows a gap.
    const double zg = z_at(b.x, b.y);
    addBox(&w, b.x, b.y, b.hx, b.hy, zg + b.height, b.yaw, b.mat, zg - 5.0);
    const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
    for (int k = 0; k < 4; ++k) {
      const double ux = (k == 0 || k == 3) ? -b.hx : b.hx, uy = k < 2 ? -b.hy : b.hy;
      Landmark l;
      l.id = lid++;
      const double x = b.x + c * ux - sn * uy, y = b.y + sn * ux + c * uy;
      l.position = Eigen::Vector3d(x, y, z_at(x, y));
      w.addLandmark(l);
    }
  }
  // Trees along both sides of every road, 8 m from its centre line, every 12 m,
  // except near the corners and near buildings.
  const Eigen::Vector2d corners[] = {{25, 25}, {175, 25}, {175, 125}, {25, 125}};
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d a = corners[side], b = corners[(side + 1) % 4];
    const Eigen::Vector2d dir = (b - a).normalized();
    const Eigen::Vector2d left(-dir.y(), dir.x());
    const double len = (b - a).norm();
    for (double t = 16.0; t <= len - 16.0; t += 12.0) {
      for (double off : {-8.0, 8.0}) {
        const Eigen::Vector2d p = a + t * dir + off * left;
        bool clear = true;
        for (const B& bb : buildings) {
          if ((p - Eigen::Vector2d(bb.x, bb.y)).norm() < std::hypot(bb.hx, bb.hy) + 3.0) {
            clear = false;
          }
        }
        if (!clear) {
          continue;
        }
        const double zg = z_at(p.x(), p.y());
        addCylinder(&w, p.x(), p.y(), 0.25, zg - 5.0, zg + 3.0, bark);
        addCylinder(&w, p.x(), p.y(), 1.8, zg + 3.0, zg + 7.0, leaves);
      }
    }
  }
  addRoadsideStructure(&w, corners, z_at, building, bark);
  s.waypoints = {{50, 25}, {175, 25}, {175, 125}, {25, 125}, {25, 25}};
  s.limits = MotionLimits{6.0, 2.5, 1.5, 0.8, 1.0, 6.0};
  const Eigen::Quaterniond tilt =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), g.normal);
  s.T_world_plane = core::Pose3(tilt, Eigen::Vector3d::Zero());
  return s;
}

}  // namespace

const std::vector<std::string>& scenarioNames() {
  static const std::vector<std::string> names = {"office", "corridor", "campus"};
  return names;
}

core::Result<Scenario> makeScenario(const std::string& name, const ScenarioOptions& options) {
  if (std::abs(options.slope_x) > 0.1 || std::abs(options.slope_y) > 0.1) {
    return core::Status::Error("world slope must be at most 0.1 (10 %) per axis");
  }
  if (name == "office") {
    return office();
  }
  if (name == "corridor") {
    return corridor();
  }
  if (name == "campus") {
    return campus(options);
  }
  return core::Status::Error("unknown world '" + name + "' (known: office, corridor, campus)");
}

}  // namespace omnimapper::sim
