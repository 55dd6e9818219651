// Scenes: cloth kinds and scene ids, static geometry (ground, bin, washing-machine front and
// drum), generation and restore, the scene cache. The Bullet world is world.cpp; the cloth motions motions.cpp.
#include "world_impl.hpp"

#include <crease/error.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

namespace crease::sim {

btTransform bt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  return btTransform(btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())), bt(Eigen::Vector3d(X.translation())));
}

// ---------------------------------------------------------------- cloth kinds and scene ids
namespace {
const std::vector<ClothKind>& kinds() {
  // Sizes from the issue; masses in simulation.md's 36-72 g range (jeans heavier and stiff).
  // The paper's protocol has five clothes, from the shirt (softest) to the jeans (hardest); the
  // fifth here is a knitted sweater panel: between them in stiffness, heavier than a towel.
  static const std::vector<ClothKind> k = {
      {"towel", 0.50, 0.30, 0.060, 0.1, 0.55},
      {"small_towel", 0.30, 0.30, 0.036, 0.1, 0.60},
      {"shirt", 0.60, 0.60, 0.072, 0.1, 0.50},
      {"jeans", 0.50, 0.40, 0.090, 0.5, 0.30},
      {"sweater", 0.45, 0.40, 0.080, 0.25, 0.45}};
  return k;
}
}  // namespace

std::vector<std::string> cloth_kind_names() {
  std::vector<std::string> n;
  for (const auto& k : kinds()) n.push_back(k.name);
  return n;
}

ClothKind cloth_kind(const std::string& name, const std::string& stiffness) {
  for (auto k : kinds()) {
    if (k.name != name) continue;
    if (stiffness == "soft") k.bending_stiffness = 0.1;
    else if (stiffness == "stiff") k.bending_stiffness = 0.5;
    else if (stiffness != "default") throw Error("cloth stiffness '" + stiffness + "': use default, soft or stiff");
    return k;
  }
  std::string known;
  for (const auto& n : cloth_kind_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown cloth kind '" + name + "'; known: " + known);
}

SheetPoint sheet_point(const ClothKind& kind, int node) {
  const int nx = static_cast<int>(std::lround(kind.length_m / kClothNodeSpacing)) + 1;
  const int ny = static_cast<int>(std::lround(kind.width_m / kClothNodeSpacing)) + 1;
  if (node < 0 || node >= nx * ny)
    throw Error("sheet_point: " + kind.name + " has nodes 0.." + std::to_string(nx * ny - 1) + ", not " + std::to_string(node));
  SheetPoint p;
  p.u_m = kind.length_m * (static_cast<double>(node % nx) / (nx - 1) - 0.5);
  p.v_m = kind.width_m * (static_cast<double>(node / nx) / (ny - 1) - 0.5);
  p.from_edge_m = std::min(kind.length_m / 2 - std::abs(p.u_m), kind.width_m / 2 - std::abs(p.v_m));
  p.farthest_corner_m = std::hypot(kind.length_m / 2 + std::abs(p.u_m), kind.width_m / 2 + std::abs(p.v_m));
  return p;
}

const char* scene_kind_name(SceneKind k) {
  switch (k) {
    case SceneKind::bin: return "bin";
    case SceneKind::drum: return "drum";
    case SceneKind::drum_empty: return "drum_empty";
    case SceneKind::bin_over_rim: return "bin_over_rim";
    case SceneKind::bin_flat: return "bin_flat";
  }
  return "?";
}

bool is_bin_scene(SceneKind k) { return k == SceneKind::bin || k == SceneKind::bin_over_rim || k == SceneKind::bin_flat; }

SceneKind scene_kind_from_name(const std::string& name) {
  for (auto k : {SceneKind::bin, SceneKind::drum, SceneKind::drum_empty, SceneKind::bin_over_rim, SceneKind::bin_flat})
    if (name == scene_kind_name(k)) return k;
  throw Error("unknown scene kind '" + name + "'; known: bin, bin_over_rim, bin_flat, drum, drum_empty");
}

std::string SceneSpec::id() const {
  std::string c;
  if (kind != SceneKind::drum_empty)
    for (const auto& n : cloths) c += (c.empty() ? "" : "+") + n;
  if (c.empty()) c = "none";
  return std::string("sim:") + scene_kind_name(kind) + ":" + c + ":" + stiffness + ":" + std::to_string(seed) +
         (state.empty() ? "" : ":" + state);
}

bool SceneSpec::is_id(const std::string& text) { return text.rfind("sim:", 0) == 0; }

SceneSpec SceneSpec::parse(const std::string& id) {
  std::vector<std::string> parts;
  std::stringstream ss(id);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  if ((parts.size() != 5 && parts.size() != 6) || parts[0] != "sim")
    throw Error("'" + id + "' is not a scene id (sim:<kind>:<cloth+cloth>:<stiffness>:<seed>[:<state>])");
  SceneSpec s;
  s.kind = scene_kind_from_name(parts[1]);
  s.cloths.clear();
  if (parts[2] != "none") {
    std::stringstream cs(parts[2]);
    for (std::string c; std::getline(cs, c, '+');) {
      cloth_kind(c);  // validates
      s.cloths.push_back(c);
    }
  }
  s.stiffness = parts[3];
  cloth_kind("towel", s.stiffness);  // validates the stiffness word
  try {
    s.seed = std::stoull(parts[4]);
  } catch (const std::exception&) {
    throw Error("scene id '" + id + "': seed '" + parts[4] + "' is not a number");
  }
  if (parts.size() == 6) s.state = parts[5];
  return s;
}

// ---------------------------------------------------------------- geometry builders
namespace {
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = (x_hint - x_hint.dot(z) * z).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = eye;
  return X;
}

void build_ground(World::Impl& w) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, -0.025);
  w.add_static_box("ground", X, {1.5, 1.5, 0.025}, 0.35);
}

BinGeometry build_bin(World::Impl& w, double yaw) {
  BinGeometry b;
  b.X_WB = Eigen::Isometry3d::Identity();
  b.X_WB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double L = b.inner_length_m, Wd = b.inner_width_m, H = b.height_m, t = b.wall_m;
  b.floor_top_z = t;
  b.rim_z = H;
  auto place = [&](const Eigen::Vector3d& c) {
    Eigen::Isometry3d X = b.X_WB;
    X.translation() = b.X_WB * c;
    return X;
  };
  const double albedo = 0.65;
  w.add_static_box("bin_floor", place({0, 0, t / 2}), {L / 2 + t, Wd / 2 + t, t / 2}, albedo);
  w.add_static_box("bin_wall_+x", place({L / 2 + t / 2, 0, H / 2}), {t / 2, Wd / 2 + t, H / 2}, albedo);
  w.add_static_box("bin_wall_-x", place({-L / 2 - t / 2, 0, H / 2}), {t / 2, Wd / 2 + t, H / 2}, albedo);
  w.add_static_box("bin_wall_+y", place({0, Wd / 2 + t / 2, H / 2}), {L / 2, t / 2, H / 2}, albedo);
  w.add_static_box("bin_wall_-y", place({0, -Wd / 2 - t / 2, H / 2}), {L / 2, t / 2, H / 2}, albedo);
  return b;
}

// A tube about the y axis through `centre` (the inside of a cylinder is not convex): `count`
// boxes of thickness `th` around inner radius `radius`, `length` long, overlapping by `overlap`.
// Stave frame: x tangential, y along the axis, z radial (outward).
void add_staves(World::Impl& w, const std::string& name, const Eigen::Vector3d& centre, int count, double radius, double th,
                double length, double overlap, double albedo) {
  const double half_width = (radius + th) * std::tan(M_PI / count) + overlap;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * (i + 0.5) / count;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d radial(std::cos(a), 0, std::sin(a));
    X.linear().col(2) = radial;
    X.linear().col(1) = Eigen::Vector3d::UnitY();
    X.linear().col(0) = Eigen::Vector3d::UnitY().cross(radial);
    X.translation() = centre + radial * (radius + th / 2);
    w.add_static_box(name, X, {half_width, length / 2, th / 2}, albedo);
  }
}

// The machine front: a panel with a round opening (as convex sectors between the opening's
// polygon and the panel's outline), a drum of staves behind it and a back plate.
MachineGeometry build_machine(World::Impl& w) {
  MachineGeometry m;
  const double opening_z = 0.45;
  m.opening_centre_W = {0, 0, opening_z};
  m.X_WM = Eigen::Isometry3d::Identity();
  m.X_WM.translation() = m.opening_centre_W;
  m.front_normal_W = Eigen::Vector3d::UnitY();
  m.drum_centre_W = m.opening_centre_W - m.front_normal_W * (m.panel_thickness_m + m.drum_depth_m / 2);
  const double r = m.opening_radius_m, t = m.panel_thickness_m;
  const double xmin = -0.30, xmax = 0.30, zmin = 0.0 - opening_z + 0.001, zmax = 0.85 - opening_z;
  const double two_pi = 2 * M_PI;
  // Convex pieces with tight bounding boxes (Bullet tests every node against every piece whose
  // box it is in): four boxes around the square that holds the opening, then per corner of that
  // square a fan of triangular prisms between the corner and the opening's arc.
  auto panel_box = [&](double x0, double x1, double z0, double z1) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = m.opening_centre_W + Eigen::Vector3d((x0 + x1) / 2, -t / 2, (z0 + z1) / 2);
    w.add_static_box("machine_front", X, {(x1 - x0) / 2, t / 2, (z1 - z0) / 2}, 0.7);
  };
  panel_box(xmin, -r, zmin, zmax);
  panel_box(r, xmax, zmin, zmax);
  panel_box(-r, r, r, zmax);
  panel_box(-r, r, zmin, -r);
  const int per_quadrant = 4;  // a 16-gon: 2.9 mm from the circle; every piece costs SDF work
  for (int q = 0; q < 4; ++q) {
    const Eigen::Vector2d corner(q == 0 || q == 3 ? r : -r, q < 2 ? r : -r);
    for (int k = 0; k < per_quadrant; ++k) {
      const double a0 = two_pi * (q + static_cast<double>(k) / per_quadrant) / 4;
      const double a1 = two_pi * (q + static_cast<double>(k + 1) / per_quadrant) / 4;
      const std::vector<Eigen::Vector2d> poly = {corner, r * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
                                                 r * Eigen::Vector2d(std::cos(a1), std::sin(a1))};
      std::vector<Eigen::Vector3d> pts;
      for (double y : {0.0, -t})
        for (const auto& p : poly) pts.push_back(m.opening_centre_W + Eigen::Vector3d(p.x(), y, p.y()));
      const std::vector<Eigen::Vector3i> faces = {{0, 1, 2}, {3, 5, 4}, {0, 3, 4}, {0, 4, 1}, {1, 4, 5}, {1, 5, 2}, {2, 5, 3}, {2, 3, 0}};
      w.add_static_convex("machine_front", pts, faces, 0.7);
    }
  }
  // Drum: staves around the axis (the inside of a cylinder is not convex), then the back.
  const double R = m.drum_radius_m, depth = m.drum_depth_m, st = 0.02;
  add_staves(w, "drum", m.opening_centre_W - Eigen::Vector3d::UnitY() * (t + depth / 2), 16, R, st, depth, 0.003, 0.45);
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = m.opening_centre_W - Eigen::Vector3d::UnitY() * (t + depth + st / 2);
  w.add_static_box("drum_back", back, {R + st, st / 2, R + st}, 0.45);
  // Door ring: staves around the opening from the front face out to lip_depth (a real machine's
  // gasket and door hinge ring stand 5-10 cm proud of the panel).
  add_staves(w, "door_ring", m.opening_centre_W + Eigen::Vector3d::UnitY() * (m.lip_depth_m / 2), 12, r, 0.015, m.lip_depth_m, 0.002, 0.25);
  return m;
}

}  // namespace

double fraction_hanging_out(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes) {
  // In front of the panel and outside the door ring's tube (over its lip, or in front of it),
  // not merely lying in the ring.
  const double ring_r = m.opening_radius_m + 0.015;
  const auto hanging = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - m.opening_centre_W;
    const double y = d.dot(m.front_normal_W);
    const double radial = (d - y * m.front_normal_W).norm();
    return y > 0.005 && (radial > ring_r || y > m.lip_depth_m + 0.005);
  });
  return nodes.empty() ? 0.0 : static_cast<double>(hanging) / static_cast<double>(nodes.size());
}

Eigen::Isometry3d lowered_camera(const Truth& t, double lower) {
  if (!t.machine) throw Error("lowered_camera: scene " + t.spec.id() + " has no machine");
  const auto& m = *t.machine;
  const Eigen::Vector3d eye = t.X_WC.translation(), axis = t.X_WC.linear().col(2);
  const double along = axis.dot(m.front_normal_W);
  if (!(along < -1e-3)) throw Error("lowered_camera: the camera of " + t.spec.id() + " does not face the machine front");
  const Eigen::Vector3d target = eye + axis * ((m.opening_centre_W - eye).dot(m.front_normal_W) / along);
  Eigen::Isometry3d X = t.X_WC;
  X.translation() = eye - Eigen::Vector3d::UnitZ() * lower;
  const Eigen::Vector3d d = (target - X.translation()).normalized();
  const double angle = std::acos(std::clamp(axis.dot(d), -1.0, 1.0));
  if (angle > 1e-9) X.linear() = Eigen::AngleAxisd(angle, axis.cross(d).normalized()).toRotationMatrix() * t.X_WC.linear();
  return X;
}

double fraction_above(const std::vector<Eigen::Vector3d>& nodes, double z) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) { return p.z() > z; });
  return static_cast<double>(n) / static_cast<double>(nodes.size());
}

double fraction_inside_drum(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) {
    // In the drum's volume (1 cm of slack for the cloth's margin), not merely behind the front:
    // a node that leaked behind the panel into the cabinet is not loaded.
    const Eigen::Vector3d d = p - m.opening_centre_W;
    const double y = d.dot(m.front_normal_W);
    return y < -m.panel_thickness_m && y > -(m.panel_thickness_m + m.drum_depth_m + 0.01) &&
           (d - y * m.front_normal_W).norm() < m.drum_radius_m + 0.01;
  });
  return static_cast<double>(n) / static_cast<double>(nodes.size());
}

double fraction_outside_machine(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) {
    return (p - m.opening_centre_W).dot(m.front_normal_W) > 0.005;
  });
  return static_cast<double>(n) / static_cast<double>(nodes.size());
}

namespace {
// Static geometry, camera and reference plane of a scene: the part that does not move.
std::unique_ptr<World::Impl> build_static(const SceneSpec& spec, Rng& rng) {
  auto w = std::make_unique<World::Impl>();
  w->truth.spec = spec;
  build_ground(*w);
  if (is_bin_scene(spec.kind)) {
    const auto bin = build_bin(*w, rng.uniform(-0.5, 0.5));
    w->truth.bin = bin;
    w->truth.reference_plane.normal = Eigen::Vector3d::UnitZ();
    w->truth.reference_plane.offset = -bin.floor_top_z;
    // Eye-in-hand observation pose above the bin; higher than in the recordings (0.45-0.6 m)
    // because this bin (0.50 x 0.38 m inside) is larger than theirs and must fit the view.
    const Eigen::Vector3d eye = bin.X_WB.translation() + Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03),
                                                                         bin.floor_top_z + rng.uniform(0.66, 0.76));
    const Eigen::Vector3d target = bin.X_WB.translation() + Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), 0);
    w->truth.X_WC = look_at(eye, target, Eigen::Vector3d::UnitX());
  } else {
    const auto m = build_machine(*w);
    // A cloth moving past the machine's ~50 convex pieces spends ~60% of the drum scene's time
    // building and looking up sparse-SDF cells (perf). 8 mm cells (a sample every 2.7 mm; the
    // thinnest machine part is 15 mm, and flat faces are interpolated exactly at any size) make
    // machine scenes 2-8x faster without leaks on the seeds checked; 12 mm leaked through the
    // drum floor on 1 of 6. Bin scenes (5 boxes) gain nothing and keep 4 mm.
    w->set_sdf_voxel(0.008);
    w->truth.machine = m;
    w->truth.reference_plane.normal = m.front_normal_W;
    w->truth.reference_plane.offset = -m.front_normal_W.dot(m.opening_centre_W);
    // In front of the door, looking from slightly above at the ring's lower lip, where a cloth
    // left behind hangs (the real recording drum/hanging_1 is taken from ~0.35 m; this pose also
    // keeps most of the opening in view for the registration).
    const Eigen::Vector3d eye = m.opening_centre_W + Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(0.48, 0.56), rng.uniform(0.02, 0.10));
    const Eigen::Vector3d target = m.opening_centre_W + Eigen::Vector3d(0, 0, -m.opening_radius_m - 0.03);
    // x hint -X: the camera faces -y, so image down is world down.
    const Eigen::Isometry3d X_WO = look_at(eye, target, -Eigen::Vector3d::UnitX());
    // The arm does not reach the observation pose exactly, and a user may move it: the camera is
    // varied up to +-10 cm per axis and +-15 deg about each of its axes around that pose. Drawn
    // from a stream of its own, so the cloth generation (the main stream) is unchanged.
    Rng camera_rng(spec.seed * 0xD6E8FEB86659FD93ull + 0x5EED);
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    const double deg = M_PI / 180.0;
    E.linear() = (Eigen::AngleAxisd(camera_rng.uniform(-15, 15) * deg, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(camera_rng.uniform(-15, 15) * deg, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(camera_rng.uniform(-15, 15) * deg, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    E.translation() = Eigen::Vector3d(camera_rng.uniform(-0.1, 0.1), camera_rng.uniform(-0.1, 0.1), camera_rng.uniform(-0.1, 0.1));
    w->truth.X_WC = X_WO * E;
  }
  return w;
}
}  // namespace

std::unique_ptr<World> World::generate(const SceneSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng(spec.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(spec.kind));
  auto w = build_static(spec, rng);
  int attempts = 0;
  if (spec.kind != SceneKind::drum_empty) {
    if (spec.cloths.empty()) throw Error("scene " + spec.id() + ": a " + scene_kind_name(spec.kind) + " scene needs at least one cloth");
    if ((spec.kind == SceneKind::drum || spec.kind == SceneKind::bin_flat) && spec.cloths.size() != 1)
      throw Error("scene " + spec.id() + ": a " + scene_kind_name(spec.kind) + " scene has exactly one cloth");
    for (std::size_t ci = 0; ci < spec.cloths.size(); ++ci) {
      const std::string& name = spec.cloths[ci];
      const bool last = ci + 1 == spec.cloths.size();
      const ClothKind kind = cloth_kind(name, spec.stiffness);
      bool ok = false;
      // Drum loads fail more often (the cloth slides back out or goes in whole): more tries, each deeper.
      const int max_attempts = is_bin_scene(spec.kind) ? 6 : 10;
      std::string last_try;
      double depth_bias = 0;
      for (int attempt = 0; attempt < max_attempts && !ok; ++attempt) {
        ++attempts;
        if (spec.kind == SceneKind::bin_over_rim && last)
          ok = drape_over_rim(*w, kind, *w->truth.bin, rng);
        else if (spec.kind == SceneKind::bin_flat)
          ok = spread_in_bin(*w, kind, *w->truth.bin, rng);
        else if (is_bin_scene(spec.kind))
          ok = drop_into_bin(*w, kind, *w->truth.bin, rng);
        else
          ok = load_into_drum(*w, kind, *w->truth.machine, rng, depth_bias, &last_try);
        if (!ok) w->remove_cloth(w->cloths.size() - 1);
      }
      if (!ok) throw SceneUnavailableError("scene " + spec.id() + ": the " + name + " did not settle in place after " + std::to_string(max_attempts) + " drops" +
                           (last_try.empty() ? std::string() : " (last: " + last_try + ")"));
    }
  }
  std::unique_ptr<World> world(new World(std::move(w)));
  auto& truth = world->impl_->truth;
  truth.generation_attempts = attempts;
  for (const auto& c : world->impl_->cloths) {
    truth.cloth_names.push_back(c.kind.name);
    truth.cloth_nodes.push_back(nodes_of(c.body));
    truth.cloth_triangles.push_back(c.triangles);
    if (spec.kind == SceneKind::drum) truth.hanging = c.set_shape.empty() ? "sheet" : "rope";
  }
  truth.generation_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return world;
}

std::unique_ptr<World> World::restore(const Truth& truth) {
  Rng rng(truth.spec.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(truth.spec.kind));
  auto w = build_static(truth.spec, rng);
  w->truth = truth;  // keeps the recorded camera (a dataset may carry an edited one)
  for (std::size_t i = 0; i < truth.cloth_nodes.size(); ++i) {
    const ClothKind kind = cloth_kind(truth.cloth_names.at(i), truth.spec.stiffness);
    auto& c = w->add_cloth(kind, Eigen::Isometry3d::Identity());
    if (static_cast<std::size_t>(c.body->m_nodes.size()) != truth.cloth_nodes[i].size())
      throw Error("scene " + truth.spec.id() + ": cloth " + std::to_string(i) + " has " + std::to_string(truth.cloth_nodes[i].size()) +
                  " nodes, a " + kind.name + " has " + std::to_string(c.body->m_nodes.size()));
    for (int n = 0; n < c.body->m_nodes.size(); ++n) {
      auto& node = c.body->m_nodes[n];
      node.m_x = node.m_q = bt(truth.cloth_nodes[i][static_cast<std::size_t>(n)]);
      node.m_v.setZero();
    }
    // Every link rests at its length in the restored shape: the folds a restored cloth has are
    // held (as friction between layers holds them), a rope's as a pile's. Bullet would do the
    // same at the first step (add_cloth's setTotalMass flags updateConstants); done here so that
    // it is plain. A generated cloth, by contrast, rests flat unless it was given a set
    // (set_cloth: the rope of a hanging scene).
    c.body->updateConstants();
    c.body->updateBounds();
    c.body->updateNormals();
  }
  return std::unique_ptr<World>(new World(std::move(w)));
}

// ---------------------------------------------------------------- scene cache
namespace {
std::mutex cache_mutex;
std::vector<std::shared_ptr<const Truth>>& cache() {
  static std::vector<std::shared_ptr<const Truth>> c;
  return c;
}
void insert(std::shared_ptr<const Truth> t) {
  auto& c = cache();
  c.erase(std::remove_if(c.begin(), c.end(), [&](const auto& x) { return x->spec.id() == t->spec.id(); }), c.end());
  c.push_back(std::move(t));
  if (c.size() > 32) c.erase(c.begin());  // bounded: a long benchmark does not grow memory
}
}  // namespace

std::shared_ptr<const Truth> find_scene(const std::string& id) {
  std::lock_guard<std::mutex> lock(cache_mutex);
  for (const auto& t : cache())
    if (t->spec.id() == id) return t;
  return nullptr;
}

std::shared_ptr<const Truth> remember_scene(Truth truth) {
  auto t = std::make_shared<const Truth>(std::move(truth));
  std::lock_guard<std::mutex> lock(cache_mutex);
  insert(t);
  return t;
}

std::shared_ptr<const Truth> cached_scene(const SceneSpec& spec) {
  if (auto t = find_scene(spec.id())) return t;
  if (!spec.state.empty())
    throw Error("scene " + spec.id() + " was changed by an episode (grasps, loads) and cannot be regenerated from its id; "
                "read it from the folder the episode saved it to");
  auto world = World::generate(spec);
  return remember_scene(world->truth());
}

}  // namespace crease::sim
