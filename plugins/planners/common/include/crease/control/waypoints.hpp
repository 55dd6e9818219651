#pragma once
// A motion through a list of way-points on any ArmDriver, for task motions that must go as far
// as the arm can (a load into a drum deeper than the arm reaches): each way-point the arm stalls
// short of is kept and the next starts from where it stopped; a way-point beyond the arm's reach
// is first brought back along the segment to what `within_reach` allows, instead of being refused
// before the arm moves (reach()'s behaviour, right for a grasp that must be reached exactly).
#include <crease/control/task_priority.hpp>

#include <string>
#include <utility>
#include <vector>

namespace crease::control {

struct WaypointResult {
  std::string name;
  bool reached = false;        // within reach()'s tolerances of the way-point as given
  bool clipped = false;        // the way-point lay beyond the arm's reach and was brought back
  double position_error_m = 0;  // from the way-point as given, where the arm stopped
  double orientation_error_rad = 0;
  double time_s = 0;
  std::size_t end_index = 0;   // TrackedMotion::endpoint / joints index where the arm stopped for it
  std::string reason;
};

struct TrackedMotion {
  std::vector<WaypointResult> waypoints;
  std::vector<Eigen::Isometry3d> endpoint;  // the end-effector every control period (base frame), the start first
  std::vector<robot::Vector> joints;        // the joints at the same instants
  double period_s = 0;
  bool complete = false;  // every way-point reached
};

/// Tracks `waypoints` (name, end-effector pose in the base frame) in order with `controller`.
TrackedMotion track_waypoints(robot::ArmDriver& arm, const std::vector<std::pair<std::string, Eigen::Isometry3d>>& waypoints,
                              const TaskPriorityController& controller, double reach_margin_m = 0.02);

}  // namespace crease::control
