#pragma once
// The Baxter's defaults, shared by the simulated `baxter` and the ROS `baxter_ros` robots: one
// description, one observation pose, one hand-eye calibration.
#include <crease/hardware.hpp>

namespace crease::baxter {

inline DescribedRobot::Defaults defaults() {
  DescribedRobot::Defaults d;
  d.description = "baxter";
  d.arm = "right";
  d.arms = {"right", "left"};
  // The right hand at (0.60, -0.30, 0.35) m in the base frame, looking straight down.
  d.observe_joints = {-0.040, -1.277, 0.989, 1.680, -0.254, 1.305, -1.361};
  // The camera at (0.45, -0.35, 0.0) m, looking forward (+x) and 15 deg down at a door about
  // 0.5 m ahead: found with the task-priority controller from the bin pose. From it the arm
  // reaches the hanging part and the opening; the drum centre, 0.75 m from the camera, is
  // beyond its reach, so the push goes as far toward it as the arm can.
  d.observe_door_joints = {-1.295, 0.482, 0.571, 2.427, -0.825, -0.692, -1.663};
  d.hand_eye = {0.06, 0.0, 0.0, 0.0, 0.0, -1.5708};
  d.lift_height_m = 0.6;
  d.lift_doc =
      "bin task: lift after closing. The paper's 1 m is beyond Baxter's reach with the hand pointing down from bin "
      "height: from the default observation pose 30/30 sampled bin grasps can lift 0.6 m, 9/30 0.8 m";
  return d;
}

}  // namespace crease::baxter
