// Judge `grasp_judge`: replays the selected grasp in the simulated scene the cloud came from
// and reports the outcome (model and criteria: crease/sim/judge.hpp, docs/simulation.md).
#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <crease/sim/judge.hpp>

#include <cstring>
#include <filesystem>
#include <cmath>
#include <map>
#include <random>

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double anchor_gap = crease::sim::JudgeParams().gripper.anchor_gap_m;
  std::string pinch_model = crease::sim::pinch_model_name(crease::sim::JudgeParams().pinch_model);
  double descent_force_limit = crease::sim::JudgeParams().descent_force_limit_N;
  double node_stiffness = crease::sim::JudgeParams().node_stiffness_N_per_m;
  double grip_force = crease::sim::JudgeParams().grip_force_N;
  double pad_friction = crease::sim::JudgeParams().pad_friction;
  double bite_min = crease::sim::JudgeParams().bite_min;
  double bite_full = crease::sim::JudgeParams().bite_full;
  std::vector<double> hand_eye_error = {0.0, 0.0};
  double tip_clearance = crease::sim::JudgeParams().tip_clearance_m;
  double depth_below_target = crease::sim::JudgeParams().depth_below_target_m;
  double approach_distance = crease::sim::JudgeParams().approach_distance_m;
  double lift_height = 0.0;
  double success_fraction = crease::sim::JudgeParams().bin_success_fraction;
  double push_depth = crease::sim::JudgeParams().push_depth_m;
  double min_inside_gain = crease::sim::JudgeParams().min_inside_gain;

  template <class A>
  void describe(A& a) {
    a.real("anchor_gap", anchor_gap, "m", 0.001, 0.2, "calibration: at this gap the nodes between the pads are attached");
    a.text("pinch_model", pinch_model, {"force_limited", "kinematic"},
           "force_limited: the descent stops at a contact force and the pinch slips under too much load; kinematic: "
           "the earlier model (tips stop tip_clearance above the surface, a pinch never slips)");
    a.real("descent_force_limit", descent_force_limit, "N", 0.1, 100.0,
           "force_limited: the descent stops at this contact force on the jaw tips");
    a.real("node_stiffness", node_stiffness, "N/m", 1.0, 1e5,
           "force_limited: stiffness of one resting 1 cm cloth cell under a tip");
    a.real("grip_force", grip_force, "N", 0.1, 200.0, "force_limited: the gripper's squeeze force");
    a.real("pad_friction", pad_friction, "", 0.01, 2.0, "force_limited: pad-cloth friction coefficient");
    a.real("bite_min", bite_min, "cells", 0.0, 50.0,
           "force_limited calibration: the pinch's bite (sum over pinched 1 cm cells of abs(sheet normal . closing)) "
           "below which the pads clamp nothing (a sliver or an edge-on sheet pulls out)");
    a.real("bite_full", bite_full, "cells", 0.01, 50.0,
           "force_limited calibration: the bite at which the pads take the gripper's whole squeeze (smoothstep between)");
    a.real_list("hand_eye_error", hand_eye_error, "m, deg", 0.0, 90.0,
                "execution noise: the arm maps the camera-frame grasp to the world through a hand-eye transform off by "
                "this translation and rotation (random direction, fixed per scene)");
    a.real("tip_clearance", tip_clearance, "m", 0.0, 0.1,
           "calibration: closest approach of the jaw tips to the bin floor / machine front");
    a.real("depth_below_target", depth_below_target, "m", -0.05, 0.1, "tips aim this far past the target");
    a.real("approach_distance", approach_distance, "m", 0.02, 0.5, "pre-grasp distance along the approach axis");
    a.real("lift_height", lift_height, "m", 0.0, 2.0,
           "bin task lift; 0 = the robot's lift (its reach), or the paper's 1 m when the descriptor has no robot");
    a.real("success_fraction", success_fraction, "", 0.0, 1.0, "bin: fraction of the cloth above the rim");
    a.real("push_depth", push_depth, "m", 0.0, 0.5, "recovery: push past the opening along the drum axis");
    a.real("min_inside_gain", min_inside_gain, "", 0.0, 1.0, "recovery: inside fraction must grow by this");
  }
};
}  // namespace

class GraspJudge final : public crease::Stage {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"grasp_judge",
            PluginKind::judge,
            "Simulates the grasp (approach, close, lift / push into the drum) with the robot's gripper in the frame's simulated scene and reports success",
            {port<SceneRef>("scene", "the simulated scene the frame came from (the picoflexx sensor's, or a file source reading a `crease sim` scene)"),
             port<GraspPose>("grasp", "the selected grasp, camera optical frame"),
             port<PoseList>("tip_path", "optional: a planner's jaw-tip path after closing (camera frame, 10 ms apart); "
                            "followed instead of the built-in lift / push", true),
             port<Report>("execution", "optional: the planner's execution report; its press_force_N and depth_below_target_m "
                          "(how the planned descent ends) replace descent_force_limit and depth_below_target", true)},
            {port<Report>("outcome", "success, full_success, reason, anchored nodes, collisions, fractions, costs")},
            crease::param_specs<Params>()};
  }
  // The fingers are the robot's gripper (one description); with no robot, the Rethink gripper.
  void connect(const crease::Hardware& hw) override { robot_ = hw.robot; }
  void configure(const crease::ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    if (robot_) {
      const auto& g = robot_->gripper();
      params_.gripper.finger_length_m = g.finger_length_m;
      params_.gripper.pad_width_m = g.pad_width_m;
      params_.gripper.finger_thickness_m = g.finger_thickness_m;
      params_.gripper.open_gap_m = g.open_gap_m;
      params_.gripper.closed_gap_m = g.closed_gap_m;
    }
    params_.gripper.anchor_gap_m = params.anchor_gap;
    params_.tip_clearance_m = params.tip_clearance;
    params_.pinch_model = crease::sim::pinch_model_from_name(params.pinch_model);
    params_.descent_force_limit_N = params.descent_force_limit;
    params_.node_stiffness_N_per_m = params.node_stiffness;
    params_.grip_force_N = params.grip_force;
    params_.pad_friction = params.pad_friction;
    params_.bite_min = params.bite_min;
    params_.bite_full = params.bite_full;
    if (params_.bite_full <= params_.bite_min)
      throw crease::Error("grasp_judge: bite_full (" + std::to_string(params_.bite_full) + ") must be above bite_min (" +
                          std::to_string(params_.bite_min) + ")");
    hand_eye_error_ = params.hand_eye_error;
    if (hand_eye_error_.size() != 2) throw crease::Error("grasp_judge: hand_eye_error needs 2 numbers (m, deg)");
    params_.depth_below_target_m = params.depth_below_target;
    params_.approach_distance_m = params.approach_distance;
    params_.lift_height_m = params.lift_height > 0 ? params.lift_height : robot_ ? robot_->lift_height_m() : 1.0;
    params_.bin_success_fraction = params.success_fraction;
    params_.push_depth_m = params.push_depth;
    params_.min_inside_gain = params.min_inside_gain;
    const auto& g = params_.gripper;
    if (!(g.closed_gap_m < g.anchor_gap_m && g.anchor_gap_m < g.open_gap_m))
      throw crease::Error("grasp_judge: need the gripper's closed_gap < anchor_gap < its open_gap (" + std::to_string(g.closed_gap_m) +
                          " < " + std::to_string(g.anchor_gap_m) + " < " + std::to_string(g.open_gap_m) + ")");
  }
  void process(crease::StageContext& ctx) override {
    using namespace crease;
    const SceneRef* scene = ctx.optional_input<SceneRef>("scene");
    if (!scene || (scene->id.empty() && scene->directory.empty()))
      throw StageError("grasp_judge needs a simulated scene, but frame '" + ctx.frame().name +
                       "' is not one (a recording?): judge frames of the picoflexx sensor's simulated scenes or of a `crease sim` dataset");
    const GraspPose& grasp = ctx.input<GraspPose>("grasp");
    std::shared_ptr<const sim::Truth> truth;
    if (!scene->id.empty()) truth = sim::find_scene(scene->id);
    if (!truth && !scene->directory.empty()) {
      // A saved `crease sim` scene: its truth is in the folder.
      truth = sim::remember_scene(sim::load_truth(scene->directory));
    }
    if (!truth) truth = sim::cached_scene(sim::SceneSpec::parse(scene->id));  // regenerate: deterministic
    const std::string scene_id = truth->spec.id();
    // Where the arm believes the camera is: the true pose, off by the hand-eye error (a random
    // direction drawn from the scene id, so every variant meets the same error in a scene).
    Eigen::Isometry3d X_WC = truth->X_WC;
    if (hand_eye_error_[0] > 0 || hand_eye_error_[1] > 0) {
      std::uint64_t h = 1469598103934665603ull;  // FNV-1a: the same seed on every platform
      for (unsigned char ch : scene_id) h = (h ^ ch) * 1099511628211ull;
      std::mt19937_64 rng(h);
      std::normal_distribution<double> n01;
      auto direction = [&]() { Eigen::Vector3d v(n01(rng), n01(rng), n01(rng)); return v.normalized(); };
      Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
      E.translation() = hand_eye_error_[0] * direction();
      E.linear() = Eigen::AngleAxisd(hand_eye_error_[1] * M_PI / 180.0, direction()).toRotationMatrix();
      X_WC = X_WC * E;
    }
    GraspPose pose_W = grasp;
    pose_W.position = X_WC * grasp.position;
    pose_W.rotation = X_WC.rotation() * grasp.rotation;
    // The judge is deterministic, so a repeated (scene, pose) (benchmark repeats) is answered
    // from memory; the first run's cost is in the report's wall_s.
    sim::JudgeParams params = params_;
    if (const auto* path = ctx.optional_input<PoseList>("tip_path"); path && !path->poses.empty()) {
      for (const auto& p : path->poses) params.tip_path_after_close.push_back(X_WC * p.position);
      params.path_dt_s = 0.01;
    }
    if (const auto* plan = ctx.optional_input<Report>("execution")) {
      if (const double* f = plan->number("press_force_N")) params.descent_force_limit_N = *f;
      if (const double* d = plan->number("depth_below_target_m")) params.depth_below_target_m = *d;
    }
    std::string key = scene_id;
    for (const auto& p : params.tip_path_after_close) key.append(reinterpret_cast<const char*>(p.data()), sizeof(double) * 3);
    key.append(reinterpret_cast<const char*>(&params.descent_force_limit_N), sizeof(double));
    key.append(reinterpret_cast<const char*>(&params.depth_below_target_m), sizeof(double));
    key.append(reinterpret_cast<const char*>(pose_W.position.data()), sizeof(double) * 3);
    key.append(reinterpret_cast<const char*>(pose_W.rotation.data()), sizeof(double) * 9);
    auto it = memo_.find(key);
    if (it == memo_.end()) it = memo_.emplace(key, sim::judge_grasp(*truth, pose_W, params)).first;
    const auto& o = it->second;
    Report r;
    r.set("success", o.success ? 1 : 0);
    if (o.task == "recovery") {
      r.set("full_success", o.full_success ? 1 : 0);
      r.set("inside_before", o.inside_before);
      r.set("inside_after", o.inside_after);
      r.set("outside_after", o.outside_after);
    } else {
      r.set("fraction_above_rim", o.fraction_above_rim);
      r.set("lift_height_m", params.lift_height_m);
    }
    r.set("collision_before_close", o.collision_before_close ? 1 : 0);
    r.set("collisions_after_close", o.collisions_after_close);
    r.set("anchored_nodes", o.anchored_nodes);
    r.set("pinched_layers", o.pinched_layers);
    r.set("pinch_face_on", o.pinch_face_on);
    if (std::isfinite(o.hold_capacity_N)) r.set("hold_capacity_N", o.hold_capacity_N);
    r.set("peak_load_N", o.peak_load_N);
    r.set("slipped", o.slipped ? 1 : 0);
    r.set("tip_height_m", o.tip_height_m);
    r.set("descent_force_N", o.descent_force_N);
    r.set("descent_force_limit_N", params.descent_force_limit_N);
    r.set("tip_depth_past_target_m", o.tip_stop_depth_m);
    r.set("target_to_cloth_m", o.target_to_cloth_m);
    r.set("target_on_cloth", o.target_to_cloth_m < 0.01 ? 1 : 0);  // recovery: on the part outside the drum
    r.set("simulated_s", o.simulated_s);
    r.set("wall_s", o.wall_s);
    r.set_text("task", o.task);
    r.set_text("pinch_model", crease::sim::pinch_model_name(params.pinch_model));
    r.set_text("motion", params.tip_path_after_close.empty() ? "built-in" : "planner tip path");
    r.set_text("reason", o.reason);
    r.set_text("scene", scene_id);
    if (!truth->hanging.empty()) r.set_text("hanging", truth->hanging);  // rope or sheet: success by shape
    if (hand_eye_error_[0] > 0 || hand_eye_error_[1] > 0) {
      r.set("hand_eye_error_m", hand_eye_error_[0]);
      r.set("hand_eye_error_deg", hand_eye_error_[1]);
    }
    if (!o.collision_with.empty()) r.set_text("collision_with", o.collision_with);
    ctx.output("outcome", std::move(r));
  }

 private:
  const crease::Robot* robot_ = nullptr;
  crease::sim::JudgeParams params_;
  std::vector<double> hand_eye_error_{0.0, 0.0};
  std::map<std::string, crease::sim::JudgeOutcome> memo_;
};

CREASE_PLUGIN(GraspJudge)
