// Planner `grasp_waypoints`: the paper's execution (section V). From the selected grasp it makes
// the end-effector way-points (pre-grasp above the target along the approach axis, grasp, close,
// then lift for the bin task or push toward the drum for the recovery task, release) and tracks
// them with the task-priority controller on the robot's arm driver, giving the joint trajectory.
// The arm, its observation pose, hand-eye and gripper come from the descriptor's `robot:`.
#include <crease/control/task_priority.hpp>
#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace {
using crease::robot::Vector;

void write_csv(const std::string& path, const crease::JointTrajectory& t) {
  std::ofstream out(path);
  out << "time_s";
  for (const auto& n : t.joint_names) out << "," << n;
  out << "\n";
  for (std::size_t k = 0; k < t.times_s.size(); ++k) {
    out << t.times_s[k];
    for (double q : t.positions[k]) out << "," << q;
    out << "\n";
  }
  if (!out) throw crease::Error("cannot write " + path);
}

// One row per joint: its range (grey band, limits at the edges), the trajectory (blue), the
// joint-limit task's activation band (light red).
void write_plot(const std::string& path, const crease::JointTrajectory& t, const crease::robot::ArmModel& m, double band) {
  const int W = 900, row = 80, H = row * m.dof() + 30;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double T = t.times_s.empty() ? 1.0 : std::max(1e-6, t.times_s.back());
  for (int j = 0; j < m.dof(); ++j) {
    const auto& J = m.joints[static_cast<std::size_t>(j)];
    const int top = 20 + j * row, bottom = top + row - 20;
    auto y = [&](double q) { return static_cast<int>(bottom - (q - J.lower) / (J.upper - J.lower) * (bottom - top)); };
    cv::rectangle(img, {60, top}, {W - 10, bottom}, cv::Scalar(235, 235, 235), cv::FILLED);
    cv::rectangle(img, {60, y(J.lower + band)}, {W - 10, bottom}, cv::Scalar(210, 210, 255), cv::FILLED);
    cv::rectangle(img, {60, top}, {W - 10, y(J.upper - band)}, cv::Scalar(210, 210, 255), cv::FILLED);
    cv::putText(img, J.name, {2, (top + bottom) / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (std::size_t k = 1; k < t.times_s.size(); ++k) {
      const cv::Point a(60 + static_cast<int>(t.times_s[k - 1] / T * (W - 70)), y(t.positions[k - 1][static_cast<std::size_t>(j)]));
      const cv::Point b(60 + static_cast<int>(t.times_s[k] / T * (W - 70)), y(t.positions[k][static_cast<std::size_t>(j)]));
      cv::line(img, a, b, cv::Scalar(180, 60, 0), 2, cv::LINE_AA);
    }
  }
  cv::putText(img, "joint positions within their limits (edges), joint-limit task band shaded; " + std::to_string(T).substr(0, 5) + " s",
              {60, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw crease::Error("cannot write " + path);
}
// The planner's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string controller;
  std::string task = "bin";
  int max_candidates = 8;
  double pregrasp_distance = 0.10, depth_below_target = 0.015, grasp_tolerance = 0.012, via_tolerance = 0.03, min_lift = 0.25,
         lift_height = 0.0, push_standoff = 0.34, joint_limit_band = 0.15, press_force = 2.0, push_below_axis = 0.0,
         landing_press_force = 0.0, landing_drop = 0.01;
  std::vector<double> push = {0.0, 0.0, 0.25};
  bool push_along_axis = false;

  template <class A>
  void describe(A& a) {
    a.text("controller", controller, {}, "task hierarchy YAML; empty = the built-in default (task_priority.yaml)");
    a.text("task", task, {"bin", "recovery"}, "bin: lift; recovery: push toward the drum");
    a.integer("max_candidates", max_candidates, 1, 1000,
              "how many of the selector's ranked candidates to try, the selected one first; 1 = the selected grasp only, as published");
    a.real("pregrasp_distance", pregrasp_distance, "m", 0.0, 0.5, "pre-grasp stand-off along the approach axis");
    a.real("depth_below_target", depth_below_target, "m", -0.05, 0.1, "jaw tips go this far past the target (as the judge)");
    a.real("press_force", press_force, "N", 0.1, 30.0,
           "the arm's force-limited descent: the approach stops where the jaw tips press this hard on what they land on (the "
           "executing world, a task's or the judge's, stops there; reported as press_force_N)");
    a.real("landing_press_force", landing_press_force, "N", 0.0, 30.0,
           "beyond the paper: a grasp whose open fingers the view shows landing on cloth (the cloud under either pad lies less "
           "than landing_drop below the target: fingertip_drop_m, reported as tip_drop_m) presses this hard instead, when "
           "harder than press_force: the tips sink into the pile and the pads take the layers under the crest, where at 2 N "
           "they stop on top and close over the crest's top alone (docs/09, \"Press where the fingers land\"). Needs the "
           "cloud input; a pad footprint the view does not see counts as landing. 0: off");
    a.real("landing_drop", landing_drop, "m", 0.0, 0.1,
           "landing_press_force: fingers that can drop at least this far below the target before touching the cloud fall "
           "freely; less, they land");
    a.real("grasp_tolerance", grasp_tolerance, "m", 0.0, 0.05,
           "a grasp way-point the arm stalls short of, within this distance (and 2 deg), is kept: the jaws close where the arm got "
           "to, which the judge's descent then aims at (the tips go 15 mm past the target, so a few mm short still reaches the "
           "cloth); 0 = the controller's own 2 mm");
    a.real("via_tolerance", via_tolerance, "m", 0.0, 0.2,
           "via points (pre-grasp, back-off, in front of the opening) the arm stalls short of, within this distance (and 2 deg), are "
           "passed on from where the arm got to: they only line up the next segment");
    a.real("min_lift", min_lift, "m", 0.0, 2.0,
           "bin task: a lift that stalls after rising at least this much is kept (the judge decides whether the cloth cleared the "
           "rim), as a push that stalls after 5 cm is");
    a.real("lift_height", lift_height, "m", 0.0, 2.0, "bin task: lift after closing; 0 = the robot's lift (what its reach allows)");
    a.real_list("push", push, "m", -1.0, 1.0, "recovery task: displacement after closing, in the grasp frame (closing, sliding, approach)");
    a.real("push_standoff", push_standoff, "m", 0.0, 1.0,
           "recovery with a drum frame: after backing off 5 cm the jaw tips go to the axis this far before the drum centre, clear "
           "of the door ring (the simulated machine: centre 0.22 m behind the front, ring 0.07 m proud)");
    a.real("push_below_axis", push_below_axis, "m", 0.0, 0.2,
           "recovery with a drum frame: the tips go to the opening and in this far below the drum axis (square to it, in the "
           "vertical plane), not along the axis itself: a hold on a flap hanging over the lower lip is not lifted to the "
           "axis first, which draws more of the cloth out over the lip than the push then takes in. The simulated "
           "machine: opening radius 0.15 m, so 0.10 goes in 5 cm over the lower lip");
    a.boolean("push_along_axis", push_along_axis,
              "recovery with a drum frame: after backing off, the hand turns its approach to the drum axis for the push, as a "
              "load enters; false keeps the grasp's orientation. A grasp from inside the opening (over_the_lip, pointing down "
              "onto the lip) pushes 9 cm deep with its own orientation and the cloth slides back out; level, the arm reaches "
              "the drum centre");
    a.real("joint_limit_band", joint_limit_band, "rad", 0.0, 1.0, "shaded in the plot (match the controller file)");
  }
};
}  // namespace

class GraspWaypoints final : public crease::Stage {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"grasp_waypoints",
            PluginKind::planner,
            "Way-points of the grasp (pre-grasp, grasp, lift by the robot's lift height / push, release) tracked by the task-priority controller on the robot's driver",
            {port<GraspPose>("grasp", "the selected grasp, camera optical frame"),
             port<PoseList>("ranked", "the selector's candidates, best first: when the selected grasp is out of reach the next "
                            "ones are tried in turn (each rehearsed on the arm model before the robot moves)", true),
             port<Transform>("drum", "recovery: the perceived drum frame (origin = drum centre, z = axis into the drum); "
                             "when connected the push goes to the opening on that axis, then along it to the centre", true),
             port<Transform>("camera_pose", "where the camera was when the frame was taken (the runtime writes it): when a stage "
                             "looked again, the arm first moves the camera there from the observation pose, and the grasp is "
                             "taken from that camera", true),
             port<Cloud>("cloud", "organised scene cloud, camera optical frame: with landing_press_force, the view under the "
                         "open fingers' pads", true)},
            {port<GraspPose>("grasp", "the grasp executed: the selected one, or the first next-ranked candidate the arm reaches"),
             port<JointTrajectory>("trajectory", "joint positions of the arm over time (100 Hz)"),
             port<PoseList>("tip_path", "the grasp point after the jaws close, every 10 ms, camera optical frame (for the judge; the jaw tips are depth_below_target beyond it along the approach axis)"),
             port<Report>("execution", "reachable, per-segment times, final errors, limit margins")},
            crease::param_specs<Params>(),
            /*needs_robot=*/true};
  }

  void connect(const crease::Hardware& hw) override { robot_ = hw.robot; }

  void configure(const crease::ParamValues& values) override {
    if (!robot_) throw crease::Error("grasp_waypoints needs a robot (the descriptor's `robot:`)");
    const Params p = crease::read_params<Params>(values);
    // Arm, observation pose, hand-eye and gripper come from the robot: one description.
    model_ = robot_->arm();
    controller_ = std::make_unique<crease::control::TaskPriorityController>(
        p.controller.empty() ? crease::control::default_controller() : crease::control::load_controller(p.controller));
    recovery_ = p.task == "recovery";
    q_observe_ = recovery_ ? robot_->door_observation_joints() : robot_->observation_joints();
    X_EC_ = robot_->hand_eye();
    pregrasp_ = p.pregrasp_distance;
    max_candidates_ = p.max_candidates;
    grasp_tolerance_ = p.grasp_tolerance;
    via_tolerance_ = p.via_tolerance;
    min_lift_ = p.min_lift;
    tip_ = robot_->gripper().finger_length_m - p.depth_below_target;
    depth_below_target_ = p.depth_below_target;
    press_force_ = p.press_force;
    landing_press_force_ = p.landing_press_force;
    landing_drop_ = p.landing_drop;
    const auto& G = robot_->gripper();
    finger_thickness_ = G.finger_thickness_m;
    pad_width_ = G.pad_width_m;
    jaw_reach_ = G.open_gap_m / 2 + G.finger_thickness_m;
    lift_ = p.lift_height > 0 ? p.lift_height : robot_->lift_height_m();
    push_ = p.push;
    if (push_.size() != 3) throw crease::Error("grasp_waypoints: push needs 3 values");
    band_ = p.joint_limit_band;
    standoff_ = p.push_standoff;
    push_below_axis_ = p.push_below_axis;
    push_along_axis_ = p.push_along_axis;
  }

  void process(crease::StageContext& ctx) override {
    using namespace crease;
    // What to try, best first: the selector's choice, then its other candidates in its own order
    // (when it ranks them), up to max_candidates. An arm that cannot reach the best grasp takes
    // the next one, as a grasp planner does, instead of failing the frame on the first.
    const GraspPose& chosen = ctx.input<GraspPose>("grasp");
    std::vector<GraspPose> tries = {chosen};
    if (const PoseList* ranked = ctx.optional_input<PoseList>("ranked"))
      for (const auto& g : ranked->poses) {
        if (static_cast<int>(tries.size()) >= max_candidates_) break;
        if ((g.position - chosen.position).norm() < 1e-9 && g.rotation.isApprox(chosen.rotation, 1e-9)) continue;
        tries.push_back(g);
      }
    const Transform* drum = ctx.optional_input<Transform>("drum");
    const Cloud* cloud = landing_press_force_ > 0 ? ctx.optional_input<Cloud>("cloud") : nullptr;
    // The camera the grasp is expressed in: the observation pose's, moved by the looks the
    // pipeline took (the runtime's camera pose against the robot's observation camera; only the
    // motion is used, so the bin and door observation poses both work).
    View view;
    view.X_BC = model_.forward(q_observe_) * X_EC_;
    if (const Transform* cam = ctx.optional_input<Transform>("camera_pose")) {
      const Eigen::Isometry3d X_moved = robot_->camera_in_base().inverse() * cam->X;
      if (X_moved.translation().norm() > 1e-4 || Eigen::AngleAxisd(X_moved.linear()).angle() > 1e-4) {
        view.X_BC = view.X_BC * X_moved;
        view.moved = true;
      }
    }
    const std::unique_ptr<robot::ArmDriver> driver = robot_->driver(q_observe_);
    // Rehearse on a simulated arm of the same model and rate (the controller is deterministic),
    // so the robot moves once, for the grasp it can reach; on a real arm a failed attempt would
    // leave it wherever it stalled.
    std::size_t pick = 0;
    int tried = 1;
    std::string first_failure;
    if (tries.size() > 1) {
      tried = 0;
      bool found = false;
      for (std::size_t i = 0; i < tries.size() && !found; ++i) {
        robot::SimulatedArm rehearsal(model_, q_observe_, 1.0 / driver->period_s());
        const Attempt a = attempt(tries[i], drum, cloud, view, rehearsal);
        ++tried;
        if (a.traj.reachable) pick = i, found = true;
        else if (i == 0) first_failure = a.traj.reason;
      }
    }
    Attempt a = attempt(tries[pick], drum, cloud, view, *driver);
    a.report.set("candidate_rank", static_cast<double>(pick));
    a.report.set("candidates_tried", tried);
    if (pick > 0) a.report.set_text("selected_grasp_failure", first_failure);
    if (!a.traj.reachable && tried > 1)
      a.traj.reason += " (and the " + std::to_string(tried - 1) + " next-ranked candidates are out of reach too)";
    a.report.set_text("reason", a.traj.reason);
    if (ctx.debug()) {
      write_csv(ctx.debug_path("trajectory.csv"), a.traj);
      write_plot(ctx.debug_path("joints.png"), a.traj, model_, band_);
    }
    const bool reachable = a.traj.reachable;
    const std::string why = a.traj.reason;
    ctx.output("trajectory", std::move(a.traj));
    ctx.output("tip_path", std::move(a.tip_path));
    ctx.output("grasp", tries[pick]);
    // A grasp the arm cannot execute ends the frame: nothing downstream (a judge) pretends it ran.
    if (!reachable) ctx.end_frame("unreachable", why);
    ctx.output("execution", std::move(a.report));
  }

  struct Attempt {
    crease::JointTrajectory traj;
    crease::PoseList tip_path;
    crease::Report report;
  };
  struct View {
    Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // the camera of the frame, robot base frame
    bool moved = false;                                       // a look moved it off the observation pose
  };

  // One grasp's way-points tracked on `arm` from the observation pose (first to the camera pose
  // the frame was taken from, when a look moved it).
  Attempt attempt(const crease::GraspPose& g, const crease::Transform* drum, const crease::Cloud* cloud, const View& view,
                  crease::robot::ArmDriver& arm) const {
    using namespace crease;
    const Eigen::Isometry3d X_BC = view.X_BC;
    const Eigen::Vector3d p = X_BC * g.position;
    const Eigen::Matrix3d R = X_BC.linear() * g.rotation;  // columns closing, sliding, approach
    // Gripper endpoint frame: z = approach, y = closing (the fingers' axis), x = y cross z.
    Eigen::Matrix3d R_ee;
    R_ee << -R.col(1), R.col(0), R.col(2);
    // The jaws are symmetric: of the two frames half a turn apart about the approach axis, take
    // the one closer to the hand's current orientation.
    Eigen::Matrix3d R_flip = R_ee;
    R_flip.col(0) = -R_ee.col(0);
    R_flip.col(1) = -R_ee.col(1);
    const Eigen::Matrix3d R0 = model_.forward(q_observe_).linear();
    if (Eigen::AngleAxisd(R_flip * R0.transpose()).angle() < Eigen::AngleAxisd(R_ee * R0.transpose()).angle()) R_ee = R_flip;
    auto pose = [&](const Eigen::Vector3d& at) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = R_ee;
      X.translation() = at;
      return X;
    };
    const Eigen::Vector3d a = R.col(2);
    // The controller tracks the endpoint; the jaw tips are `finger_length` beyond it.
    const Eigen::Vector3d p_tip = p;
    const Eigen::Vector3d p_ee = p_tip - a * tip_;
    const Eigen::Vector3d after = recovery_ ? Eigen::Vector3d(p_ee + R * Eigen::Vector3d(push_[0], push_[1], push_[2]))
                                            : Eigen::Vector3d(p_ee + Eigen::Vector3d(0, 0, lift_));
    std::vector<std::pair<std::string, Eigen::Isometry3d>> waypoints = {
        {"pregrasp", pose(p_ee - a * pregrasp_)}, {"grasp", pose(p_ee)}, {recovery_ ? "push" : "lift", pose(after)}};
    if (view.moved) waypoints.insert(waypoints.begin(), {"look", X_BC * X_EC_.inverse()});
    if (recovery_ && drum) {
      // The paper: move toward the drum centre. Tips to the axis in front of the opening, then
      // along the axis to the perceived centre (base frame); or, `push_below_axis` under it, in
      // over the lower lip.
      const Eigen::Vector3d z_B = X_BC.linear() * drum->z_axis();
      // Down, square to the axis (the base's z is up).
      Eigen::Vector3d down = -(Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(z_B) * z_B);
      down = down.norm() > 1e-6 ? Eigen::Vector3d(down.normalized()) : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
      const Eigen::Vector3d c_B = X_BC * drum->origin() + down * push_below_axis_;
      waypoints.pop_back();
      waypoints.push_back({"back_off", pose(p_ee - a * 0.05)});
      // The push's hand: the grasp's, or turned so the tips point along the axis (the jaws'
      // closing axis kept as near the grasp's as that allows).
      Eigen::Isometry3d X_push = pose(Eigen::Vector3d::Zero());
      Eigen::Vector3d a_push = a;
      if (push_along_axis_) {
        a_push = z_B.normalized();
        Eigen::Vector3d y = R_ee.col(1) - R_ee.col(1).dot(a_push) * a_push;
        if (y.norm() < 1e-3) y = R_ee.col(0) - R_ee.col(0).dot(a_push) * a_push;
        y.normalize();
        X_push.linear().col(0) = y.cross(a_push);
        X_push.linear().col(1) = y;
        X_push.linear().col(2) = a_push;
      }
      auto push_pose = [&](const Eigen::Vector3d& tip) {
        Eigen::Isometry3d X = X_push;
        X.translation() = tip - a_push * tip_;
        return X;
      };
      waypoints.push_back({"to_opening", push_pose(c_B - z_B * standoff_)});
      waypoints.push_back({"push", push_pose(c_B)});
    }

    Attempt out;
    JointTrajectory& traj = out.traj;
    for (const auto& j : model_.joints) traj.joint_names.push_back(j.name);
    traj.times_s.push_back(0);
    traj.positions.emplace_back(q_observe_.data(), q_observe_.data() + q_observe_.size());
    Report& report = out.report;
    report.set_text("task", recovery_ ? "recovery" : "bin");
    // How the descent ends, for whatever executes the plan in a world (a task, the judge). Where
    // the view shows the fingers landing on cloth, the landing press.
    double press = press_force_;
    if (cloud) {
      const double drop = fingertip_drop_m(*cloud, g, jaw_reach_, finger_thickness_, pad_width_);
      const bool lands = !(drop >= landing_drop_);  // an unseen footprint (NaN) counts as landing
      if (std::isfinite(drop)) report.set("tip_drop_m", drop);
      report.set("fingers_land", lands ? 1 : 0);
      if (lands) press = std::max(press, landing_press_force_);
    }
    report.set("press_force_N", press);
    report.set("depth_below_target_m", depth_below_target_);
    traj.reachable = true;
    double t = 0, worst_margin = 1e9, next_tip_sample = 0;
    PoseList& tip_path = out.tip_path;
    const Eigen::Isometry3d X_CB = X_BC.inverse();
    for (const auto& [name, X] : waypoints) {
      const auto r = control::reach(arm, X, controller_.get(), control::Method::task_priority);
      for (const auto& q : r.trajectory) {
        // The tip path is sampled every 10 ms whatever the driver's rate (the judge's clock).
        if (arm.gripper_closed() && t + 1e-9 >= next_tip_sample) {
          next_tip_sample += 0.01;
          const Eigen::Isometry3d X_BE = model_.forward(q);
          GraspPose tip;
          tip.position = X_CB * (X_BE.translation() + X_BE.linear().col(2) * tip_);
          tip.rotation = X_CB.linear() * X_BE.linear();
          tip_path.poses.push_back(tip);
        }
        t += arm.period_s();
        traj.times_s.push_back(t);
        traj.positions.emplace_back(q.data(), q.data() + q.size());
        for (int i = 0; i < model_.dof(); ++i)
          worst_margin = std::min({worst_margin, q[i] - model_.joints[static_cast<std::size_t>(i)].lower,
                                   model_.joints[static_cast<std::size_t>(i)].upper - q[i]});
      }
      report.set(name + "_time_s", r.time_s);
      report.set(name + "_position_error_m", r.position_error_m);
      report.set(name + "_orientation_error_rad", r.orientation_error_rad);
      // The grasp way-point: a stall a few mm short (a joint held at its limit band) is kept, the
      // jaws close where the arm is, and the judge descends there, not to the perceived target.
      const bool grasp_short = !r.reached && name == "grasp" && r.trajectory.size() > 1 && r.position_error_m <= grasp_tolerance_ &&
                               r.orientation_error_rad <= 0.035;
      if (grasp_short) report.set("grasp_short_of_target_m", r.position_error_m);
      if (name == "grasp" && (r.reached || grasp_short)) {
        arm.set_gripper(true);
        next_tip_sample = t;
      }
      // Recovery pushes toward the drum centre as far as the arm goes: a push that stalls short
      // of the centre, after moving the cloth at least 5 cm in, is kept (and reported).
      if (!r.reached && recovery_ && name == "push" && r.trajectory.size() > 1 &&
          (model_.forward(r.trajectory.back()).translation() - model_.forward(r.trajectory.front()).translation()).norm() > 0.05) {
        report.set("push_short_of_centre_m", r.position_error_m);
        continue;
      }
      // Via points only line up the next segment: a stall within `via_tolerance` goes on from there.
      const bool via = name == "pregrasp" || name == "back_off" || name == "to_opening";
      if (!r.reached && via && r.position_error_m <= via_tolerance_ && r.orientation_error_rad <= 0.035) {
        report.set(name + "_short_of_target_m", r.position_error_m);
        continue;
      }
      // A lift that stalls high enough is kept: whether the cloth cleared the rim is the judge's call.
      if (!r.reached && name == "lift" && r.trajectory.size() > 1 &&
          model_.forward(r.trajectory.back()).translation().z() - model_.forward(r.trajectory.front()).translation().z() >= min_lift_) {
        report.set("lift_short_of_target_m", r.position_error_m);
        continue;
      }
      // The look: the arm must have held the camera where the frame was taken from (a few mm).
      if (!r.reached && name == "look" && r.position_error_m <= 0.003 && r.orientation_error_rad <= 0.01) continue;
      if (!r.reached && !grasp_short) {
        traj.reachable = false;
        traj.reason = name + ": " + r.reason;
        break;
      }
    }
    arm.set_gripper(false);  // release
    if (traj.reachable) traj.reason = "all way-points reached";
    report.set("reachable", traj.reachable ? 1 : 0);
    report.set("duration_s", t);
    report.set("min_joint_limit_margin_rad", worst_margin);
    report.set_text("reason", traj.reason);
    return out;
  }

 private:
  const crease::Robot* robot_ = nullptr;
  crease::robot::ArmModel model_;
  std::unique_ptr<crease::control::TaskPriorityController> controller_;
  Vector q_observe_;
  Eigen::Isometry3d X_EC_ = Eigen::Isometry3d::Identity();
  bool recovery_ = false;
  double pregrasp_ = 0.1, grasp_tolerance_ = 0.012, via_tolerance_ = 0.03, min_lift_ = 0.25, lift_ = 1.0, band_ = 0.15, tip_ = 0.1, standoff_ = 0.34,
         depth_below_target_ = 0.015, press_force_ = 2.0, landing_press_force_ = 0.0, landing_drop_ = 0.01, finger_thickness_ = 0.01,
         pad_width_ = 0.02, jaw_reach_ = 0.045;
  int max_candidates_ = 8;
  std::vector<double> push_;
  double push_below_axis_ = 0;
  bool push_along_axis_ = false;
};

CREASE_PLUGIN(GraspWaypoints)
