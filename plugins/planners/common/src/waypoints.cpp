#include <crease/control/waypoints.hpp>

#include <algorithm>

namespace crease::control {

TrackedMotion track_waypoints(robot::ArmDriver& arm, const std::vector<std::pair<std::string, Eigen::Isometry3d>>& waypoints,
                              const TaskPriorityController& controller, double reach_margin_m) {
  const auto& m = arm.model();
  TrackedMotion out;
  out.period_s = arm.period_s();
  out.endpoint.push_back(m.forward(arm.joint_positions()));
  out.joints.push_back(arm.joint_positions());
  out.complete = true;
  for (const auto& [name, goal] : waypoints) {
    WaypointResult w;
    w.name = name;
    Eigen::Isometry3d target = goal;
    double distance = 0, max_reach = 0;
    if (!within_reach(m, goal.translation(), &distance, &max_reach)) {
      // Bisect along the segment from where the hand is for the farthest point within reach
      // (less the margin): the shoulder distance is convex along a segment, so one crossing.
      const Eigen::Vector3d from = out.endpoint.back().translation(), to = goal.translation();
      const Eigen::Vector3d shoulder = (m.mount * m.joints[0].origin).translation();
      double lo = 0, hi = 1;
      for (int i = 0; i < 40; ++i) {
        const double mid = (lo + hi) / 2;
        ((from + mid * (to - from) - shoulder).norm() <= max_reach - reach_margin_m ? lo : hi) = mid;
      }
      target.translation() = from + lo * (to - from);
      w.clipped = true;
    }
    const ReachResult r = reach(arm, target, &controller, Method::task_priority);
    for (const auto& q : r.trajectory) {
      out.endpoint.push_back(m.forward(q));
      out.joints.push_back(q);
    }
    w.end_index = out.endpoint.size() - 1;
    const Eigen::Isometry3d at = m.forward(arm.joint_positions());
    const auto e = pose_error(at, goal);
    w.position_error_m = e.head<3>().norm();
    w.orientation_error_rad = e.tail<3>().norm();
    w.reached = r.reached && !w.clipped;
    w.time_s = r.time_s;
    w.reason = w.clipped ? "beyond reach (" + std::to_string(distance) + " m from the shoulder, reach " + std::to_string(max_reach) +
                               " m): went as far as the arm goes, " + r.reason
                         : r.reason;
    out.complete = out.complete && w.reached;
    out.waypoints.push_back(std::move(w));
  }
  return out;
}

}  // namespace crease::control
