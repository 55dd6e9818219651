// The grasp outcome judge (model stated in judge.hpp).
#include "world_impl.hpp"

#include <crease/error.hpp>
#include <crease/sim/judge.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <unordered_map>

namespace crease::sim {

const char* pinch_model_name(PinchModel m) { return m == PinchModel::kinematic ? "kinematic" : "force_limited"; }
PinchModel pinch_model_from_name(const std::string& name) {
  if (name == "force_limited") return PinchModel::force_limited;
  if (name == "kinematic") return PinchModel::kinematic;
  throw Error("unknown pinch model '" + name + "'; known: force_limited, kinematic");
}

namespace {

// Which cloth nodes rest on something, seen along `up`: on the base plane (normal along `up`; within a node's
// contact margin), in contact with a static body, or on another resting layer a layer's
// thickness below. Layers, not slopes: a node of the same cloth within 3 cm on the flat patch
// (a neighbour along the surface) never supports it, so a sheet hanging straight down or the
// flank of a standing ridge does not hold itself up. A column model of a pile, hand-written
// because Bullet reports no contact forces for position-based soft bodies.
std::vector<std::vector<char>> resting_nodes(const World::Impl& w, const Eigen::Vector3d& up, const Plane& base,
                                             const std::vector<const btCollisionObject*>& not_support) {
  constexpr double cell = 0.01, base_contact = 0.008, min_gap = 0.002, max_gap = 0.014, reach = 0.01, same_cloth_rest = 0.03;
  std::vector<std::vector<char>> rests(w.cloths.size());
  struct Ref { double h; Eigen::Vector2d uv; int cloth, node; };
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  std::vector<Ref> refs;
  for (std::size_t c = 0; c < w.cloths.size(); ++c) {
    const btSoftBody* b = w.cloths[c].body;
    rests[c].assign(static_cast<std::size_t>(b->m_nodes.size()), 0);
    for (int r = 0; r < b->m_rcontacts.size(); ++r) {
      const auto& rc = b->m_rcontacts[r];
      if (std::find(not_support.begin(), not_support.end(), rc.m_cti.m_colObj) != not_support.end()) continue;
      rests[c][static_cast<std::size_t>(rc.m_node - &b->m_nodes[0])] = 1;
    }
    for (int n = 0; n < b->m_nodes.size(); ++n) {
      const Eigen::Vector3d x = eig(b->m_nodes[n].m_x);
      if (base.signed_distance(x) < base_contact) rests[c][static_cast<std::size_t>(n)] = 1;
      refs.push_back({x.dot(up), {x.dot(e1), x.dot(e2)}, static_cast<int>(c), n});
    }
  }
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) { return a.h < b.h; });
  std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;  // resting refs by cell
  auto key = [&](int i, int j) { return (static_cast<std::int64_t>(i) << 32) ^ static_cast<std::int64_t>(static_cast<std::uint32_t>(j)); };
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const Ref& r = refs[k];
    char& rest = rests[static_cast<std::size_t>(r.cloth)][static_cast<std::size_t>(r.node)];
    const int i = static_cast<int>(std::floor(r.uv.x() / cell)), j = static_cast<int>(std::floor(r.uv.y() / cell));
    for (int di = -1; di <= 1 && !rest; ++di)
      for (int dj = -1; dj <= 1 && !rest; ++dj) {
        auto it = grid.find(key(i + di, j + dj));
        if (it == grid.end()) continue;
        for (std::size_t q : it->second) {
          const Ref& s = refs[q];
          const double dh = r.h - s.h;
          if (dh < min_gap || dh > max_gap || (r.uv - s.uv).norm() > reach) continue;
          if (s.cloth == r.cloth) {
            const auto& rest_xy = w.cloths[static_cast<std::size_t>(r.cloth)].rest;
            if ((rest_xy[static_cast<std::size_t>(r.node)] - rest_xy[static_cast<std::size_t>(s.node)]).norm() < same_cloth_rest) continue;
          }
          rest = 1;
          break;
        }
      }
    if (rest) grid[key(i, j)].push_back(k);
  }
  return rests;
}

}  // namespace

double pinch_capacity_N(double bite, const JudgeParams& P) {
  const double u = std::clamp((bite - P.bite_min) / std::max(1e-9, P.bite_full - P.bite_min), 0.0, 1.0);
  return 2 * P.pad_friction * P.grip_force_N * u * u * (3 - 2 * u);
}

JudgeOutcome judge_grasp(const Truth& scene, const GraspPose& pose, const JudgeParams& P) {
  const auto t0 = std::chrono::steady_clock::now();
  const Gripper& g = P.gripper;
  if (g.closed_gap_m >= g.anchor_gap_m || g.anchor_gap_m >= g.open_gap_m)
    throw Error("grasp judge: need closed_gap < anchor_gap < open_gap (got " + std::to_string(g.closed_gap_m) + ", " +
                std::to_string(g.anchor_gap_m) + ", " + std::to_string(g.open_gap_m) + ")");
  Eigen::Matrix3d R = pose.rotation;
  if (!R.allFinite() || !pose.position.allFinite() || std::abs(R.determinant() - 1) > 1e-3 ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    throw InputError("grasp judge: the grasp frame is not a rotation (columns closing, sliding, approach)");
  const Eigen::Vector3d c = R.col(0), s = R.col(1), a = R.col(2);
  const bool force_limited = P.pinch_model == PinchModel::force_limited;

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
  const std::vector<const btCollisionObject*> finger_objects = {fingers[0], fingers[1]};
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
  constexpr double cloth_margin = 0.004;  // the cloth's collision margin (scene.cpp)
  const Plane& ref = scene.reference_plane;

  // Contact force on the jaw tips (force_limited): resting cloth nodes under either tip's
  // footprint, each a spring compressed through the cloth margin.
  auto tip_force = [&](const Eigen::Vector3d& tip, double gap) {
    const Eigen::Vector3d up = -a;
    Plane base = ref;
    if (base.normal.dot(up) < 0) { base.normal = -base.normal; base.offset = -base.offset; }
    const auto rests = resting_nodes(w, up, base, finger_objects);
    double force = 0;
    for (std::size_t ci = 0; ci < w.cloths.size(); ++ci) {
      const btSoftBody* b = w.cloths[ci].body;
      for (int n = 0; n < b->m_nodes.size(); ++n) {
        if (!rests[ci][static_cast<std::size_t>(n)]) continue;
        const Eigen::Vector3d l = R.transpose() * (eig(b->m_nodes[n].m_x) - tip);
        if (l.z() > cloth_margin || l.z() < -0.01 || std::abs(l.y()) > g.pad_width_m / 2 + cloth_margin) continue;
        const double off = gap / 2 + g.finger_thickness_m / 2;
        if (std::min(std::abs(l.x() - off), std::abs(l.x() + off)) > g.finger_thickness_m / 2 + cloth_margin) continue;
        force += P.node_stiffness_N_per_m * (cloth_margin - l.z());
      }
    }
    return force;
  };

  // Approach: from `approach_distance` back, to `depth_below_target` past the target. Kinematic
  // model: the tips stop `tip_clearance` short of the reference surface. Force-limited: they
  // stop where the contact force reaches the limit (or `min_tip_clearance` short of the surface).
  const double tip_extent = std::abs(c.dot(ref.normal)) * (g.open_gap_m / 2 + g.finger_thickness_m) + std::abs(s.dot(ref.normal)) * g.pad_width_m / 2;
  // The descent aims `depth_below_target` past the target; with a planner's path, past where the
  // arm put the target point when the jaws closed (it may have stalled a few mm short of it; the
  // planner's tip path is of the target point, the tips being depth_below_target beyond).
  const Eigen::Vector3d tip_goal =
      (P.tip_path_after_close.empty() ? pose.position : P.tip_path_after_close.front()) + a * P.depth_below_target_m;
  const Eigen::Vector3d start = tip_goal - a * P.approach_distance_m;
  double travel = P.approach_distance_m;
  const double descent_rate = -a.dot(ref.normal);  // clearance lost per metre of travel
  const double clearance = force_limited ? P.min_tip_clearance_m : P.tip_clearance_m;
  if (descent_rate > 1e-6) travel = std::min(travel, (ref.signed_distance(start) - tip_extent - clearance) / descent_rate);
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
    if (force_limited) {
      o.descent_force_N = tip_force(tip, g.open_gap_m);
      if (o.descent_force_N >= P.descent_force_limit_N) {
        o.descent_force_stop = true;
        o.tip_stop_depth_m = (tip - start).norm() - P.approach_distance_m + P.depth_below_target_m;
        break;
      }
    }
  }
  o.tip_height_m = ref.signed_distance(tip);
  o.tip_stop_depth_m = (tip - pose.position).dot(a);

  // Close; attach the nodes between the pads when the gap passes anchor_gap.
  const int close_steps = std::max(1, static_cast<int>(std::lround(P.close_time_s / World::kStep)));
  std::vector<int> anchored(w.cloths.size(), 0);
  bool attached = false;
  for (int i = 1; i <= close_steps; ++i) {
    const double gap = g.open_gap_m + (g.closed_gap_m - g.open_gap_m) * i / close_steps;
    place(tip, gap);
    if (!attached && gap <= g.anchor_gap_m) {
      attached = true;
      struct Pinched { double centre_distance, across; std::size_t cloth; int node; };
      std::vector<Pinched> pinched;
      for (std::size_t ci = 0; ci < w.cloths.size(); ++ci) {
        btSoftBody* b = w.cloths[ci].body;
        for (int n = 0; n < b->m_nodes.size(); ++n) {
          const Eigen::Vector3d l = R.transpose() * (eig(b->m_nodes[n].m_x) - tip);
          if (std::abs(l.x()) > gap / 2 + cloth_margin || std::abs(l.y()) > g.pad_width_m / 2 + 0.002 || l.z() > 0.003 ||
              l.z() < -g.finger_length_m)
            continue;
          pinched.push_back({std::hypot(l.y(), l.z() + 0.01), l.x(), ci, n});
        }
      }
      if (P.max_pinched_nodes > 0 && pinched.size() > static_cast<std::size_t>(P.max_pinched_nodes)) {
        std::sort(pinched.begin(), pinched.end(), [](const Pinched& x, const Pinched& y) { return x.centre_distance < y.centre_distance; });
        pinched.resize(static_cast<std::size_t>(P.max_pinched_nodes));
      }
      {
        auto by_centre = pinched;
        std::sort(by_centre.begin(), by_centre.end(), [](const Pinched& x, const Pinched& y) { return x.centre_distance < y.centre_distance; });
        for (const auto& q : by_centre) o.pinched_nodes.emplace_back(static_cast<int>(q.cloth), q.node);
        if (!by_centre.empty())
          o.pinch_from_edge_m = sheet_point(w.cloths[by_centre.front().cloth].kind, by_centre.front().node).from_edge_m;
      }
      // Layers: pinched nodes grouped by their position across the gap (a layer is one sheet).
      std::vector<double> across;
      for (const auto& q : pinched) {
        btSoftBody* b = w.cloths[q.cloth].body;
        const Eigen::Vector3d x = eig(b->m_nodes[q.node].m_x);
        const int k = q.across >= 0 ? 0 : 1;
        b->appendAnchor(q.node, fingers[k], bt(Eigen::Vector3d(finger_pose[k].inverse() * x)), true, 1);
        ++anchored[q.cloth];
        across.push_back(q.across);
      }
      std::sort(across.begin(), across.end());
      // How squarely each pinched node's sheet faces the pads: |n . closing| from the sheet's
      // normal there (area-weighted over its triangles). A sheet caught edge-on buckles between
      // the pads and slips; only sheet faces pressed face-on carry friction.
      for (const auto& q : pinched) {
        const btSoftBody* b = w.cloths[q.cloth].body;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (int f = 0; f < b->m_faces.size(); ++f) {
          const auto& face = b->m_faces[f];
          const btSoftBody::Node* node = &b->m_nodes[q.node];
          if (face.m_n[0] != node && face.m_n[1] != node && face.m_n[2] != node) continue;
          normal += eig((face.m_n[1]->m_x - face.m_n[0]->m_x).cross(face.m_n[2]->m_x - face.m_n[0]->m_x));
        }
        const double face_on = normal.norm() > 0 ? std::abs(normal.normalized().dot(c)) : 0.0;
        o.pinch_face_on += face_on;
      }
      for (std::size_t k = 0; k < across.size(); ++k)
        if (k == 0 || across[k] - across[k - 1] > cloth_margin) ++o.pinched_layers;
    }
    step(tip);
  }
  for (std::size_t ci = 0; ci < anchored.size(); ++ci) {
    o.anchored_nodes += anchored[ci];
    if (anchored[ci] > 0 && (o.grasped_cloth < 0 || anchored[ci] > anchored[static_cast<std::size_t>(o.grasped_cloth)]))
      o.grasped_cloth = static_cast<int>(ci);
  }
  o.hold_capacity_N = force_limited ? pinch_capacity_N(o.pinch_face_on, P) : std::numeric_limits<double>::infinity();

  // The load on the pinch: the weight of the held cloths' nodes that rest on nothing. Above
  // the capacity the cloth slips out of the pads: every anchor is released.
  const int load_every = std::max(1, static_cast<int>(std::lround(P.load_check_s / World::kStep)));
  auto release = [&]() {
    for (auto& cl : w.cloths) {
      cl.body->m_anchors.clear();
      for (int k = 0; k < cl.body->m_nodes.size(); ++k) cl.body->m_nodes[k].m_battach = 0;
    }
  };
  auto check_load = [&]() {
    if (!force_limited || o.slipped || o.anchored_nodes == 0 || step_count % load_every) return;
    const auto rests = resting_nodes(w, Eigen::Vector3d::UnitZ(), Plane{Eigen::Vector3d::UnitZ(), 0.0}, finger_objects);
    double load = 0;
    for (std::size_t ci = 0; ci < w.cloths.size(); ++ci) {
      if (!anchored[ci]) continue;
      const btSoftBody* b = w.cloths[ci].body;
      const double node_weight = w.cloths[ci].kind.mass_kg * 9.81 / b->m_nodes.size();
      for (int n = 0; n < b->m_nodes.size(); ++n)
        if (!rests[ci][static_cast<std::size_t>(n)]) load += node_weight;
    }
    o.peak_load_N = std::max(o.peak_load_N, load);
    if (load > o.hold_capacity_N) {
      o.slipped = true;
      release();
    }
  };

  double jaw_gap = g.closed_gap_m;  // after closing; opened again before the recovery withdraws
  auto move = [&](const Eigen::Vector3d& to, double speed) {
    const Eigen::Vector3d from = tip;
    const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / speed / World::kStep)));
    for (int i = 1; i <= n; ++i) {
      tip = from + (to - from) * (static_cast<double>(i) / n);
      place(tip, jaw_gap);
      step(tip);
      check_load();
      for (auto* f : fingers)
        if (w.touches_static(f, nullptr)) { ++o.collisions_after_close; break; }
    }
  };
  auto hold = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / World::kStep)); ++i) {
      step(tip);
      check_load();
    }
  };

  if (o.anchored_nodes == 0) {
    o.reason = o.collision_before_close ? "finger collision with " + o.collision_with + " before closing, then an empty grasp"
               : o.descent_force_stop  ? "empty grasp: the jaws stopped on the cloth with nothing between them"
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
      check_load();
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
    // Held there before letting go, as a planned path ends (the loop's pushes): letting go the
    // moment the hand stops leaves the cloth swinging over the lip, and it slides back out.
    hold(P.hold_s);
  }

  // Outcome.
  std::string slip_note;
  if (o.slipped) {
    char text[160];
    std::snprintf(text, sizeof text, " (slipped out of the pinch: %.2f N of load over the %.2f N that %d pinched nodes hold)", o.peak_load_N,
                  o.hold_capacity_N, o.anchored_nodes);
    slip_note = text;
  }
  if (o.anchored_nodes > 0) {
    auto nodes = world->cloth_nodes();
    const auto& grasped = nodes[static_cast<std::size_t>(o.grasped_cloth)];
    if (o.task == "bin") {
      o.fraction_above_rim = fraction_above(grasped, scene.bin->rim_z);
      o.success = o.fraction_above_rim > P.bin_success_fraction;
      o.reason = o.success ? "cloth lifted out of the bin"
                           : "cloth slipped: " + std::to_string(static_cast<int>(100 * o.fraction_above_rim)) + "% of it above the rim" + slip_note;
    } else {
      const auto& m = *scene.machine;
      o.inside_before = fraction_inside_drum(m, scene.cloth_nodes[static_cast<std::size_t>(o.grasped_cloth)]);
      o.inside_at_release = fraction_inside_drum(m, nodes[static_cast<std::size_t>(o.grasped_cloth)]);
      release();
      // The jaws open before the hand withdraws, as the gripper does: withdrawn closed, the pads
      // that held the cloth drag it back out over the lip.
      const int open_steps = std::max(1, static_cast<int>(std::lround(P.close_time_s / World::kStep)));
      for (int i = 1; i <= open_steps; ++i) {
        jaw_gap = g.closed_gap_m + (g.open_gap_m - g.closed_gap_m) * (static_cast<double>(i) / open_steps);
        place(tip, jaw_gap);
        step(tip);
      }
      move(m.opening_centre_W + m.front_normal_W * 0.15, P.push_speed_mps);
      hold(P.settle_s);
      nodes = world->cloth_nodes();
      const auto& after = nodes[static_cast<std::size_t>(o.grasped_cloth)];
      o.inside_after = fraction_inside_drum(m, after);
      o.outside_after = fraction_outside_machine(m, after);
      o.outside_before = fraction_outside_machine(m, scene.cloth_nodes[static_cast<std::size_t>(o.grasped_cloth)]);
      // More of it inside, or none of it left outside: a small flap pushed in whole gains less
      // than `min_inside_gain` and is still a success (the loop's next look finds nothing).
      o.success = o.inside_after >= o.inside_before + P.min_inside_gain || (o.outside_before > 0 && o.outside_after == 0.0);
      o.full_success = o.success && o.outside_after == 0.0;
      o.reason = o.full_success ? "cloth fully inside the drum" : o.success ? "more of the cloth inside the drum" : "cloth not pushed in" + slip_note;
    }
  }
  o.cloth_nodes_after = world->cloth_nodes();
  o.simulated_s = step_count * World::kStep;
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace crease::sim
