#pragma once
// The grasp outcome judge: replays a grasp in the simulated world and says whether it worked.
//
// Physical model (stated, since it decides the numbers): the two fingers are kinematic boxes
// that collide with the cloth while they descend (they can push a ridge aside) and while they
// close. Bullet's soft-contact friction ignores squeeze force, so a friction pinch never holds
// (simulation.md: 0/21); instead, when the jaw gap passes `anchor_gap_m`, the cloth nodes that lie
// between the pads are attached to the finger on their side (appendAnchor) and the jaws go on
// closing to `closed_gap_m`. The jaw tips never go closer than `tip_clearance_m` to the reference
// surface (bin floor / machine front), standing for the arm's force-limited descent; this is the
// calibration that decides whether flat cloth can be picked (4 mm: yes, 9 mm: no).
#include <crease/sim/scene.hpp>
#include <string>
#include <vector>

namespace crease::sim {

/// Rethink electric parallel gripper (hardware.md), narrow extended fingers by default.
struct Gripper {
  double finger_length_m = 0.1127;
  double pad_width_m = 0.02;       // along the sliding axis
  double finger_thickness_m = 0.01;
  double open_gap_m = 0.07;
  double closed_gap_m = 0.006;
  double anchor_gap_m = 0.016;     // nodes between the pads at this gap are held
};

struct JudgeParams {
  Gripper gripper;
  double approach_distance_m = 0.12;   // start this far back along the approach axis
  double depth_below_target_m = 0.015; // jaw tips aim this far past the target
  double tip_clearance_m = 0.009;      // closest the tips come to the reference surface
  double approach_speed_mps = 0.15;
  double close_time_s = 0.3;
  double lift_height_m = 1.0;          // bin task
  double lift_speed_mps = 0.3;
  double hold_s = 1.0;
  double bin_success_fraction = 0.9;   // of the grasped cloth's nodes above the rim after the hold
  double push_depth_m = 0.25;          // recovery: past the opening, along the drum axis
  double push_speed_mps = 0.2;
  double settle_s = 1.0;               // recovery: after release
  double min_inside_gain = 0.05;       // recovery success: inside fraction grows by this much
  /// Optional end-effector (jaw-tip) path after closing, world frame, replacing the built-in
  /// task motion (a planner's trajectory); sampled every `path_dt_s`.
  std::vector<Eigen::Vector3d> tip_path_after_close;
  double path_dt_s = World::kStep;
};

struct JudgeOutcome {
  bool success = false;
  bool full_success = false;     // recovery: no part outside the opening afterwards
  std::string task;              // "bin" or "recovery"
  std::string reason;            // why it failed, or what happened
  int anchored_nodes = 0;
  int grasped_cloth = -1;
  bool collision_before_close = false;  // the approach stopped at a contact with the bin / machine
  std::string collision_with;
  int collisions_after_close = 0;  // control steps with a finger inside static geometry
  double fraction_above_rim = 0;   // bin
  double inside_before = 0, inside_after = 0, outside_after = 0;  // recovery
  double tip_stop_depth_m = 0;     // how far past the target the tips got
  /// Distance from the grasp target to the nearest true cloth node (recovery: nearest node
  /// outside the drum, in front of the front face): is the target on the cloth at all?
  double target_to_cloth_m = 0;
  double simulated_s = 0, wall_s = 0;
  std::vector<Eigen::Vector3d> tip_path;  // sampled jaw-tip centre (world)
};

/// Judges `pose_W` (world frame; columns closing, sliding, approach) in a fresh copy of the
/// scene. Deterministic.
JudgeOutcome judge_grasp(const Truth& scene, const GraspPose& pose_W, const JudgeParams& params);

}  // namespace crease::sim
