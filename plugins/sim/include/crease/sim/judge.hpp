#pragma once
// The grasp outcome judge: replays a grasp in the simulated world and says whether it worked.
//
// Physical model (stated, since it decides the numbers; docs/simulation.md has the table).
// The two fingers are kinematic boxes that collide with the cloth while they descend (they can
// push a ridge aside) and while they close. Bullet's soft-contact friction ignores squeeze force,
// so a friction pinch never holds (simulation.md: 0/21); instead, when the jaw gap passes
// `anchor_gap_m`, the cloth nodes between the pads are attached to the finger on their side
// (appendAnchor) and the jaws go on closing to `closed_gap_m`. Two pinch models:
//
//  * `force_limited` (default). Descent: the arm moves in until the contact force on the jaw
//    tips reaches `descent_force_limit_N`, as a force-limited (impedance-controlled) arm does.
//    Only cloth that rests on something (the reference surface, the bin, or another layer that
//    rests) pushes back; each such node under a tip is a spring of `node_stiffness_N_per_m`
//    compressed through the cloth's contact margin. Loose cloth above the tips (a ridge standing
//    up) is pushed aside, not pressed. Hold: the pinch carries at most
//    2 * pad_friction * grip_force_N * smoothstep((b - bite_min) / (bite_full - bite_min)),
//    b = sum_i |n_i . closing| the pinch's *bite* (n_i: the sheet normal at pinched node i, so b
//    counts the 1 cm cells pressed face-on). Coulomb friction on both pads under the gripper's
//    squeeze, once the pads clamp cloth: a sliver of one or two cells, or a sheet caught edge-on
//    (jaws closing along a crest, or on a flat sheet), buckles and pulls out instead of being
//    clamped; a bite of a few face-on cells takes the whole squeeze. The load is the weight of the grasped cloth's nodes that rest on nothing
//    (checked every `load_check_s`); above the capacity, the cloth slips out: every anchor goes.
//  * `kinematic` (the earlier model, kept to compare with). The jaw tips stop `tip_clearance_m`
//    short of the reference surface whatever lies on it, and an anchored pinch never slips.
#include <crease/sim/scene.hpp>
#include <limits>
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

enum class PinchModel { force_limited, kinematic };
const char* pinch_model_name(PinchModel m);
PinchModel pinch_model_from_name(const std::string& name);  // throws Error listing the models

struct JudgeParams {
  Gripper gripper;
  PinchModel pinch_model = PinchModel::force_limited;
  // force_limited: descent and hold (see the model above).
  double descent_force_limit_N = 2.0;     // Baxter's force-limited descent onto a surface
  double node_stiffness_N_per_m = 300.0;  // one resting 1 cm cloth cell under a tip
  double grip_force_N = 20.0;             // Rethink electric gripper squeeze (moving-force limit)
  double pad_friction = 0.5;              // rubber pad on cotton
  // Calibration (seeds 500-509, docs/simulation.md): the bite where the pads start to clamp and
  // where they take the whole squeeze, in face-on 1 cm cells.
  double bite_min = 2.0;
  double bite_full = 2.6;
  double load_check_s = 0.05;
  /// Scripted judge validation only: keep at most this many pinched nodes (those nearest the
  /// jaw centre), to pose "a pinch of one or two nodes". 0 = no limit.
  int max_pinched_nodes = 0;
  double approach_distance_m = 0.12;   // start this far back along the approach axis
  double depth_below_target_m = 0.015; // jaw tips aim this far past the target
  double tip_clearance_m = 0.009;      // kinematic: closest the tips come to the reference surface
  double min_tip_clearance_m = 0.001;  // force_limited: the arm's own stop above the surface
  double approach_speed_mps = 0.15;
  double close_time_s = 0.3;
  double lift_height_m = 1.0;          // bin task
  double lift_speed_mps = 0.3;
  double hold_s = 1.0;                 // after the lift / push (built-in or planned), before the outcome
  double bin_success_fraction = 0.9;   // of the grasped cloth's nodes above the rim after the hold
  double push_depth_m = 0.25;          // recovery: past the opening, along the drum axis
  double push_speed_mps = 0.2;
  double settle_s = 1.0;               // recovery: after release
  double min_inside_gain = 0.05;       // recovery success: inside fraction grows by this much (or nothing is left outside)
  /// Optional end-effector (jaw-tip) path after closing, world frame, replacing the built-in
  /// task motion (a planner's trajectory); sampled every `path_dt_s`. It is the grasp point's path
  /// (the tips `depth_below_target` beyond it); its first point, where the arm had it when the
  /// jaws closed, is what the descent aims past.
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
  double inside_at_release = 0;  // recovery: the grasped cloth's fraction inside the drum as the jaws let go
  double outside_before = 0;     // recovery: the grasped cloth's fraction outside the machine before the grasp
  double tip_stop_depth_m = 0;     // how far past the target the tips got
  double tip_height_m = 0;         // jaw-tip height above the reference surface where the descent stopped
  double descent_force_N = 0;      // contact force on the tips when the descent stopped
  bool descent_force_stop = false; // the descent stopped at the force limit (on cloth)
  int pinched_layers = 0;          // distinct cloth layers between the pads
  double pinch_face_on = 0;        // sum over pinched nodes of |sheet normal . closing axis|
  double hold_capacity_N = 0;      // most load the pinch can carry
  double peak_load_N = 0;          // largest load it carried
  bool slipped = false;            // the cloth slipped out of the pinch
  /// Distance from the grasp target to the nearest true cloth node (recovery: nearest node
  /// outside the drum, in front of the front face): is the target on the cloth at all?
  double target_to_cloth_m = 0;
  double simulated_s = 0, wall_s = 0;
  std::vector<Eigen::Vector3d> tip_path;  // sampled jaw-tip centre (world)
  /// Every cloth's nodes when the judge stopped (world): bin, the grasp still held up after the
  /// hold; recovery, after the release and settle. An episode's next scene starts from these.
  std::vector<std::vector<Eigen::Vector3d>> cloth_nodes_after;
  /// The pinched nodes (cloth, node), nearest the jaws' centre first: where the cloth is held.
  std::vector<std::pair<int, int>> pinched_nodes;
  /// Where on its sheet the pinch holds the cloth: the node nearest the jaws' centre, its distance
  /// from the flat sheet's edge (scene.hpp `sheet_point`); NaN when nothing is pinched. A pick
  /// near the edge holds a long tail, and the loop's recorded picks within 6 cm of the edge slip
  /// and hang out of the door after their load about three times as often (docs/09, session 29).
  double pinch_from_edge_m = std::numeric_limits<double>::quiet_NaN();
};

/// The force-limited pinch's hold capacity for a bite of `bite` face-on cells (the model above).
double pinch_capacity_N(double bite, const JudgeParams& params);

/// Judges `pose_W` (world frame; columns closing, sliding, approach) in a fresh copy of the
/// scene. Deterministic.
JudgeOutcome judge_grasp(const Truth& scene, const GraspPose& pose_W, const JudgeParams& params);

}  // namespace crease::sim
