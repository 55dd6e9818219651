// The grasp outcome judge (model stated in judge.hpp).
#include "world_impl.hpp"

#include <crease/error.hpp>
#include <crease/sim/judge.hpp>

#include <chrono>
#include <cmath>

namespace crease::sim {

JudgeOutcome judge_grasp(const Truth& scene, const GraspPose& pose, const JudgeParams& P) {
  const auto t0 = std::chrono::steady_clock::now();
  const Gripper& g = P.gripper;
  if (g.closed_gap_m >= g.anchor_gap_m || g.anchor_gap_m >= g.open_gap_m)
    throw Error("grasp judge: need closed_gap < anchor_gap < open_gap (got " + std::to_string(g.closed_gap_m) + ", " +
                std::to_string(g.anchor_gap_m) + ", " + std::to_string(g.open_gap_m) + ")");
  Eigen::Matrix3d R = pose.rotation;
  if (!R.allFinite() || std::abs(R.determinant() - 1) > 1e-3 || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    throw InputError("grasp judge: the grasp frame is not a rotation (columns closing, sliding, approach)");
  const Eigen::Vector3d c = R.col(0), s = R.col(1), a = R.col(2);

  auto world = World::restore(scene);
  auto& w = world->impl();
  JudgeOutcome o;
  o.task = scene.machine ? "recovery" : "bin";
  o.target_to_cloth_m = 1e9;
  for (const auto& cloth : scene.cloth_nodes)
    for (const auto& x : cloth)
      if (!scene.machine || (x - scene.machine->opening_centre_W).dot(scene.machine->front_normal_W) > 0)
        o.target_to_cloth_m = std::min(o.target_to_cloth_m, (x - pose.position).norm());
  const Eigen::Vector3d half(g.finger_thickness_m / 2, g.pad_width_m / 2, g.finger_length_m / 2);
  btRigidBody* fingers[2] = {w.add_kinematic_box("finger+", half), w.add_kinematic_box("finger-", half)};
  Eigen::Isometry3d finger_pose[2];
  auto place = [&](const Eigen::Vector3d& tip, double gap) {
    for (int k = 0; k < 2; ++k) {
      const double sign = k == 0 ? 1.0 : -1.0;
      finger_pose[k] = Eigen::Isometry3d::Identity();
      finger_pose[k].linear() = R;
      finger_pose[k].translation() = tip - a * (g.finger_length_m / 2) + sign * c * (gap / 2 + g.finger_thickness_m / 2);
      const btTransform X = bt(finger_pose[k]);
      fingers[k]->setWorldTransform(X);
      fingers[k]->getMotionState()->setWorldTransform(X);  // Bullet derives the kinematic velocity
    }
  };
  int step_count = 0;
  auto step = [&](const Eigen::Vector3d& tip) {
    w.step();
    if (++step_count % 12 == 0) o.tip_path.push_back(tip);
  };

  // Approach: from `approach_distance` back, to `depth_below_target` past the target, but the
  // jaw tips stop `tip_clearance` short of the reference surface.
  const Plane& ref = scene.reference_plane;
  const double tip_extent = std::abs(c.dot(ref.normal)) * (g.open_gap_m / 2 + g.finger_thickness_m) + std::abs(s.dot(ref.normal)) * g.pad_width_m / 2;
  const Eigen::Vector3d tip_goal = pose.position + a * P.depth_below_target_m;
  const Eigen::Vector3d start = tip_goal - a * P.approach_distance_m;
  double travel = P.approach_distance_m;
  const double descent_rate = -a.dot(ref.normal);  // clearance lost per metre of travel
  if (descent_rate > 1e-6)
    travel = std::min(travel, (ref.signed_distance(start) - tip_extent - P.tip_clearance_m) / descent_rate);
  travel = std::max(0.0, travel);
  o.tip_stop_depth_m = travel - P.approach_distance_m + P.depth_below_target_m;
  const int approach_steps = std::max(1, static_cast<int>(std::ceil(travel / P.approach_speed_mps / World::kStep)));
  Eigen::Vector3d tip = start;
  // The approach stops at the first contact with the bin or machine, as a force-limited arm
  // would: the fingers stay at their last free position and close there.
  for (int i = 1; i <= approach_steps; ++i) {
    const Eigen::Vector3d next = start + a * (travel * i / approach_steps);
    place(next, g.open_gap_m);
    std::string with;
    bool hit = false;
    for (auto* f : fingers)
      if (w.touches_static(f, &with)) { hit = true; break; }
    if (hit) {
      o.collision_before_close = true;
      o.collision_with = with;
      o.tip_stop_depth_m = (tip - start).norm() - P.approach_distance_m + P.depth_below_target_m;
      place(tip, g.open_gap_m);
      break;
    }
    tip = next;
    step(tip);
  }

  // Close; attach the nodes between the pads when the gap passes anchor_gap.
  const int close_steps = std::max(1, static_cast<int>(std::lround(P.close_time_s / World::kStep)));
  std::vector<int> anchored(w.cloths.size(), 0);
  bool attached = false;
  constexpr double cloth_margin = 0.004;
  for (int i = 1; i <= close_steps; ++i) {
    const double gap = g.open_gap_m + (g.closed_gap_m - g.open_gap_m) * i / close_steps;
    place(tip, gap);
    if (!attached && gap <= g.anchor_gap_m) {
      attached = true;
      for (std::size_t ci = 0; ci < w.cloths.size(); ++ci) {
        btSoftBody* b = w.cloths[ci].body;
        for (int n = 0; n < b->m_nodes.size(); ++n) {
          const Eigen::Vector3d x = eig(b->m_nodes[n].m_x);
          const Eigen::Vector3d l = R.transpose() * (x - tip);
          if (std::abs(l.x()) > gap / 2 + cloth_margin || std::abs(l.y()) > g.pad_width_m / 2 + 0.002 || l.z() > 0.003 ||
              l.z() < -g.finger_length_m)
            continue;
          const int k = l.x() >= 0 ? 0 : 1;
          b->appendAnchor(n, fingers[k], bt(Eigen::Vector3d(finger_pose[k].inverse() * x)), true, 1);
          ++anchored[ci];
        }
      }
    }
    step(tip);
  }
  for (std::size_t ci = 0; ci < anchored.size(); ++ci) {
    o.anchored_nodes += anchored[ci];
    if (anchored[ci] > 0 && (o.grasped_cloth < 0 || anchored[ci] > anchored[static_cast<std::size_t>(o.grasped_cloth)]))
      o.grasped_cloth = static_cast<int>(ci);
  }

  auto move = [&](const Eigen::Vector3d& to, double speed) {
    const Eigen::Vector3d from = tip;
    const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / speed / World::kStep)));
    for (int i = 1; i <= n; ++i) {
      tip = from + (to - from) * (static_cast<double>(i) / n);
      place(tip, g.closed_gap_m);
      step(tip);
      for (auto* f : fingers)
        if (w.touches_static(f, nullptr)) { ++o.collisions_after_close; break; }
    }
  };
  auto hold = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / World::kStep)); ++i) step(tip);
  };

  if (o.anchored_nodes == 0) {
    o.reason = o.collision_before_close ? "finger collision with " + o.collision_with + " before closing, then an empty grasp"
                                        : "empty grasp: no cloth between the jaws";
  } else if (P.tip_path_after_close.size() >= 2) {
    // Follow the planned path, shifted so it starts where the tips are (the approach may have
    // stopped short of the planned grasp), interpolated at the simulation's own step.
    const Eigen::Vector3d shift = tip - P.tip_path_after_close.front();
    const auto& path = P.tip_path_after_close;
    const double duration = P.path_dt_s * static_cast<double>(path.size() - 1);
    for (double t = World::kStep; t <= duration + 1e-9; t += World::kStep) {
      const double u = t / P.path_dt_s;
      const std::size_t k = std::min(path.size() - 2, static_cast<std::size_t>(u));
      const double f = std::min(1.0, u - static_cast<double>(k));
      tip = shift + path[k] + f * (path[k + 1] - path[k]);
      place(tip, g.closed_gap_m);
      step(tip);
      for (auto* fg : fingers)
        if (w.touches_static(fg, nullptr)) { ++o.collisions_after_close; break; }
    }
    hold(P.hold_s);
  } else if (o.task == "bin") {
    move(tip + Eigen::Vector3d(0, 0, P.lift_height_m), P.lift_speed_mps);
    hold(P.hold_s);
  } else {
    const auto& m = *scene.machine;
    const Eigen::Vector3d n = m.front_normal_W, O = m.opening_centre_W;
    move(tip - a * 0.03, P.push_speed_mps);  // back off the surface
    // To the axis in front of the door ring (clear of its lip), then in along the axis.
    const double standoff = std::max({0.03, m.lip_depth_m + 0.04, (tip - O).dot(n)});
    move(tip + n * std::max(0.0, standoff - (tip - O).dot(n)), P.push_speed_mps);
    move(O + n * standoff, P.push_speed_mps);
    move(O - n * (m.panel_thickness_m + P.push_depth_m), P.push_speed_mps);
  }

  // Outcome.
  if (o.anchored_nodes > 0) {
    auto nodes = world->cloth_nodes();
    const auto& grasped = nodes[static_cast<std::size_t>(o.grasped_cloth)];
    if (o.task == "bin") {
      o.fraction_above_rim = fraction_above(grasped, scene.bin->rim_z);
      o.success = o.fraction_above_rim > P.bin_success_fraction;
      o.reason = o.success ? "cloth lifted out of the bin" : "cloth slipped: " + std::to_string(static_cast<int>(100 * o.fraction_above_rim)) + "% of it above the rim";
    } else {
      const auto& m = *scene.machine;
      o.inside_before = fraction_inside_drum(m, scene.cloth_nodes[static_cast<std::size_t>(o.grasped_cloth)]);
      for (auto& cl : w.cloths) {  // release
        cl.body->m_anchors.clear();
        for (int k = 0; k < cl.body->m_nodes.size(); ++k) cl.body->m_nodes[k].m_battach = 0;
      }
      move(m.opening_centre_W + m.front_normal_W * 0.15, P.push_speed_mps);
      hold(P.settle_s);
      nodes = world->cloth_nodes();
      const auto& after = nodes[static_cast<std::size_t>(o.grasped_cloth)];
      o.inside_after = fraction_inside_drum(m, after);
      o.outside_after = fraction_outside_machine(m, after);
      o.success = o.inside_after >= o.inside_before + P.min_inside_gain;
      o.full_success = o.success && o.outside_after == 0.0;
      o.reason = o.full_success ? "cloth fully inside the drum" : o.success ? "more of the cloth inside the drum" : "cloth not pushed in";
    }
  }
  o.simulated_s = step_count * World::kStep;
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace crease::sim
