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
  // The camera at (0.55, -0.45, 0.40) m, looking forward (+x) and 15 deg down at the door
  // 0.56 m ahead, which puts the door at the Baxter's shoulder height, where its reach with the
  // hand level is longest (a machine on a pedestal, or the robot lowered). Found with the
  // task-priority controller from the bin pose (joint margin 0.18 rad). From it the arm reaches
  // 91% of a grid of grasps on the front, 0.15 m above the camera to 0.40 m below it, 0.4 m wide
  // (the hanging part is 0.17-0.40 m below), with the jaws closing either way; from the earlier pose at bin height,
  // (0.45, -0.35, 0.0), it reached none lower than 0.15 m below the camera, and 33 of the
  // loop's 37 recovery grasps were unreachable. The drum centre, 0.78 m from the camera, is
  // beyond reach: the push goes as far toward it as the arm can.
  d.observe_door_joints = {-1.177, -0.453, 1.910, 2.441, 0.820, -0.521, -1.742};
  d.hand_eye = {0.06, 0.0, 0.0, 0.0, 0.0, -1.5708};
  d.lift_height_m = 0.6;
  d.lift_doc =
      "bin task: lift after closing. The paper's 1 m is beyond Baxter's reach with the hand pointing down from bin "
      "height: from the default observation pose 30/30 sampled bin grasps can lift 0.6 m, 9/30 0.8 m";
  return d;
}

}  // namespace crease::baxter
