// Scenario: one built-in world together with the closed loop its robot drives.
//
// Worlds (all in metres, world frame = local ENU, z up):
//  * "office"   about 30 x 20 m: a corridor, five rooms with doors, furniture
//               boxes and pillars, floor and ceiling at 2.8 m. The loop goes
//               through three rooms on one side of the corridor, back along the
//               corridor (re-driving its first metres), and through a fourth room.
//  * "corridor" a 60 x 2.4 m straight featureless corridor (degenerate along its
//               axis for laser matching); a stadium-shaped loop up and back.
//  * "campus"   about 200 x 150 m outdoors: buildings as boxes, trees as
//               cylinders, a ground plane with a gentle constant slope
//               (ScenarioOptions), and a 150 x 100 m road loop.
//
// The loop is a cyclic list of waypoints in the "plane frame": the frame of
// the plane the robot drives on. T_world_plane maps it into the world
// (identity indoors; a constant tilt for a sloped campus ground).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/sim/world.h"

namespace omnimapper::sim {

/// Limits of the ground-truth motion (SI units).
struct MotionLimits {
  double max_speed = 1.0;      ///< m/s
  double corner_speed = 0.4;   ///< m/s through a waypoint corner of 90 deg
  double max_accel = 0.5;      ///< m/s^2, forward
  double max_yaw_rate = 1.0;   ///< rad/s
  double max_yaw_accel = 2.0;  ///< rad/s^2
  double lookahead = 0.6;      ///< m, pure-pursuit look-ahead distance
};

struct Scenario {
  World world;
  std::vector<Eigen::Vector2d> waypoints;  ///< cyclic, in the plane frame; [0] is the start
  MotionLimits limits;
  core::Pose3 T_world_plane;  ///< the driving plane in the world
  bool outdoor = false;
};

struct ScenarioOptions {
  double slope_x = 0.01;   ///< campus ground grade dz/dx (unitless), |.| <= 0.1
  double slope_y = 0.005;  ///< campus ground grade dz/dy
};

/// "office", "corridor" or "campus"; an error lists the known names.
core::Result<Scenario> makeScenario(const std::string& name, const ScenarioOptions& options = {});

/// The names makeScenario() knows, in a fixed order.
const std::vector<std::string>& scenarioNames();

}  // namespace omnimapper::sim
