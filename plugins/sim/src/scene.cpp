// Scene generation: static geometry (ground, bin, washing-machine front and drum), cloth patches
// and the scripted drops that crumple them. Settings: ../shared/docs/simulation.md.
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

// ---------------------------------------------------------------- Bullet world
World::Impl::Impl() {
  world = std::make_unique<btSoftRigidDynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
  const btVector3 g(0, 0, btScalar(-9.81));
  world->setGravity(g);
  auto& info = world->getWorldInfo();
  info.m_gravity = g;  // the soft-body world keeps its own gravity (simulation.md pitfall)
  info.m_dispatcher = &dispatcher;
  info.m_broadphase = &broadphase;
  info.air_density = btScalar(1.2);
  // More buckets than the default 2383: a cloth moving past dozens of machine pieces keeps
  // ~10^4-10^5 cells alive, and lookups walk the bucket chains.
  info.m_sparsesdf.Initialize(100003, 256 * 1024);
  info.m_sparsesdf.setDefaultVoxelsz(btScalar(0.004));  // the 0.25 m default leaks through thin parts
  info.m_sparsesdf.Reset();
}

World::Impl::~Impl() {
  for (auto& c : cloths) {
    world->removeSoftBody(c.body);
    delete c.body;
  }
  for (auto& b : statics) world->removeRigidBody(b->body.get());
  for (auto& b : kinematics) world->removeRigidBody(b->body.get());
}

namespace {
// Splits each triangle until no edge is longer than `max_edge`, so the camera's rasteriser
// (which bounds triangles by their projected corners) stays exact under lens distortion.
void subdivide(Mesh& m, double max_edge) {
  for (int pass = 0; pass < 12; ++pass) {
    std::vector<Eigen::Vector3i> out;
    bool split = false;
    for (const auto& t : m.triangles) {
      double longest = 0;
      int k = 0;
      for (int e = 0; e < 3; ++e) {
        const double l = (m.vertices[t[e]] - m.vertices[t[(e + 1) % 3]]).norm();
        if (l > longest) { longest = l; k = e; }
      }
      if (longest <= max_edge) { out.push_back(t); continue; }
      split = true;
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      m.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
      const int mid = static_cast<int>(m.vertices.size()) - 1;
      out.push_back({a, mid, c});
      out.push_back({mid, b, c});
    }
    m.triangles.swap(out);
    if (!split) break;
  }
}
}  // namespace

void World::Impl::add_static_convex(const std::string& name, const std::vector<Eigen::Vector3d>& points_W,
                                    const std::vector<Eigen::Vector3i>& faces, double albedo) {
  auto b = std::make_unique<Body>();
  b->name = name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points_W) centre += p;
  centre /= static_cast<double>(points_W.size());
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& p : points_W) hull->addPoint(bt(Eigen::Vector3d(p - centre)), false);
  hull->recalcLocalAabb();
  hull->setMargin(btScalar(0.001));
  b->shape = std::move(hull);
  btTransform X;
  X.setIdentity();
  X.setOrigin(bt(centre));
  b->motion = std::make_unique<btDefaultMotionState>(X);
  btRigidBody::btRigidBodyConstructionInfo ci(0, b->motion.get(), b->shape.get());
  ci.m_friction = btScalar(0.8);
  b->body = std::make_unique<btRigidBody>(ci);
  b->body->setUserPointer(b.get());
  world->addRigidBody(b->body.get());
  Mesh m{name, points_W, faces, albedo};
  subdivide(m, 0.03);
  static_meshes.push_back(std::move(m));
  statics.push_back(std::move(b));
}

void World::Impl::add_static_box(const std::string& name, const Eigen::Isometry3d& X_W, const Eigen::Vector3d& h, double albedo) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 8; ++i)
    p.push_back(X_W * Eigen::Vector3d((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z()));
  // Outward-wound faces of the box corners indexed by bits (x, y, z).
  const std::vector<Eigen::Vector3i> f = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                          {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  add_static_convex(name, p, f, albedo);
}

btRigidBody* World::Impl::add_kinematic_box(const std::string& name, const Eigen::Vector3d& h) {
  auto b = std::make_unique<Body>();
  b->name = name;
  auto box = std::make_unique<btBoxShape>(bt(h));
  box->setMargin(btScalar(0.001));
  b->shape = std::move(box);
  b->motion = std::make_unique<btDefaultMotionState>();
  btRigidBody::btRigidBodyConstructionInfo ci(0, b->motion.get(), b->shape.get());
  ci.m_friction = btScalar(0.8);
  b->body = std::make_unique<btRigidBody>(ci);
  b->body->setCollisionFlags(b->body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  b->body->setActivationState(DISABLE_DEACTIVATION);
  b->body->setUserPointer(nullptr);  // kinematic: not a static obstacle
  world->addRigidBody(b->body.get());
  auto* raw = b->body.get();
  kinematics.push_back(std::move(b));
  return raw;
}

World::Impl::ClothBody& World::Impl::add_cloth(const ClothKind& kind, const Eigen::Isometry3d& X) {
  constexpr double spacing = 0.01;  // simulation.md: 10 mm nodes
  const int rx = static_cast<int>(std::lround(kind.length_m / spacing)) + 1;
  const int ry = static_cast<int>(std::lround(kind.width_m / spacing)) + 1;
  const double L = kind.length_m, Wd = kind.width_m;
  auto corner = [&](double x, double y) { return bt(Eigen::Vector3d(X * Eigen::Vector3d(x, y, 0))); };
  btSoftBody* psb = btSoftBodyHelpers::CreatePatch(world->getWorldInfo(), corner(-L / 2, -Wd / 2), corner(L / 2, -Wd / 2),
                                                   corner(-L / 2, Wd / 2), corner(L / 2, Wd / 2), rx, ry, 0, true);
  psb->m_materials[0]->m_kLST = btScalar(0.9);
  btSoftBody::Material* bend = psb->appendMaterial();
  bend->m_kLST = btScalar(kind.bending_stiffness);
  psb->generateBendingConstraints(2, bend);
  psb->m_cfg.piterations = 10;
  psb->m_cfg.kDF = btScalar(0.8);
  psb->m_cfg.kCHR = btScalar(1.0);
  psb->m_cfg.kKHR = btScalar(0.5);
  psb->m_cfg.kAHR = btScalar(0.9);
  psb->m_cfg.kDP = btScalar(0.01);
  // Soft-rigid only: cloth-cloth contact is our own node separation (separate_cloth_nodes),
  // because Bullet's VF_SS has no self-collision and CL_SS|CL_SELF silently disables it.
  psb->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  psb->getCollisionShape()->setMargin(btScalar(0.004));
  psb->setTotalMass(btScalar(kind.mass_kg), false);
  world->addSoftBody(psb);
  ClothBody c;
  c.kind = kind;
  c.body = psb;
  c.rest.resize(static_cast<std::size_t>(rx * ry));
  for (int iy = 0; iy < ry; ++iy)
    for (int ix = 0; ix < rx; ++ix)
      c.rest[static_cast<std::size_t>(iy * rx + ix)] = {-L / 2 + ix * L / (rx - 1), -Wd / 2 + iy * Wd / (ry - 1)};
  const btSoftBody::Node* base = &psb->m_nodes[0];
  for (int f = 0; f < psb->m_faces.size(); ++f) {
    const auto& face = psb->m_faces[f];
    c.triangles.push_back({static_cast<int>(face.m_n[0] - base), static_cast<int>(face.m_n[1] - base), static_cast<int>(face.m_n[2] - base)});
  }
  cloths.push_back(std::move(c));
  return cloths.back();
}

void World::Impl::remove_cloth(std::size_t i) {
  world->removeSoftBody(cloths[i].body);
  delete cloths[i].body;
  cloths.erase(cloths.begin() + static_cast<long>(i));
}

void World::Impl::set_damping(double d) {
  for (auto& c : cloths) c.body->m_cfg.kDP = btScalar(d);
}

void World::Impl::step() {
  world->stepSimulation(btScalar(World::kStep), 0, btScalar(World::kStep));
  // Collect SDF cells unused for 24 steps (Bullet's demos collect every frame, with 256): fewer
  // live cells, shorter chains; the drum scene generates 2.5x faster, with identical results.
  world->getWorldInfo().m_sparsesdf.GarbageCollect(24);
  separate_cloth_nodes();
}

// Cloth-cloth contact as a thickness constraint between nodes (position-based, as in PBD
// cloth): any two nodes closer than `self_contact_distance_m` that are not mesh neighbours are
// pushed apart and their approach velocity removed. With 10 mm nodes and 8 mm distance, no node
// can cross a triangle without coming that close to one of its corners. Hand-written because
// Bullet 3.24's soft-soft colliders either skip self-collision or misbehave (simulation.md).
void World::Impl::separate_cloth_nodes() {
  struct Ref { std::int64_t key; int cloth; int node; };
  const double h = self_contact_distance_m;
  std::vector<Ref> refs;
  auto cell = [&](const btVector3& x, int d0, int d1, int d2) {
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(x.x() / h)) + d0 + (1 << 20);
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(x.y() / h)) + d1 + (1 << 20);
    const std::int64_t iz = static_cast<std::int64_t>(std::floor(x.z() / h)) + d2 + (1 << 20);
    return (ix << 42) | (iy << 21) | iz;
  };
  for (int c = 0; c < static_cast<int>(cloths.size()); ++c) {
    auto& nodes = cloths[static_cast<std::size_t>(c)].body->m_nodes;
    for (int i = 0; i < nodes.size(); ++i) refs.push_back({cell(nodes[i].m_x, 0, 0, 0), c, i});
  }
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    return a.key != b.key ? a.key < b.key : (a.cloth != b.cloth ? a.cloth < b.cloth : a.node < b.node);
  });
  const double rest_skip2 = 0.015 * 0.015;  // direct and diagonal neighbours in the patch
  // Cells as ranges of the sorted node list; every pair of nodes is visited once, from the
  // lower of the two cells (its own cell and 13 "forward" neighbours).
  std::vector<std::pair<std::int64_t, std::pair<std::size_t, std::size_t>>> cells;
  for (std::size_t i = 0; i < refs.size();) {
    std::size_t j = i;
    while (j < refs.size() && refs[j].key == refs[i].key) ++j;
    cells.push_back({refs[i].key, {i, j}});
    i = j;
  }
  auto separate = [&](const Ref& ra, const Ref& rb) {
    auto& ca = cloths[static_cast<std::size_t>(ra.cloth)];
    if (ra.cloth == rb.cloth &&
        (ca.rest[static_cast<std::size_t>(ra.node)] - ca.rest[static_cast<std::size_t>(rb.node)]).squaredNorm() < rest_skip2)
      return;
    auto& na = ca.body->m_nodes[ra.node];
    auto& nb = cloths[static_cast<std::size_t>(rb.cloth)].body->m_nodes[rb.node];
    btVector3 d = na.m_x - nb.m_x;
    const btScalar dist2 = d.length2();
    if (dist2 >= btScalar(h * h) || dist2 < btScalar(1e-14)) return;
    const btScalar wa = na.m_im, wb = nb.m_im;
    if (wa + wb <= 0) return;
    const btScalar dist = btSqrt(dist2);
    d /= dist;
    const btScalar corr = btScalar(h) - dist;
    na.m_x += d * (corr * wa / (wa + wb));
    nb.m_x -= d * (corr * wb / (wa + wb));
    const btScalar approach = (na.m_v - nb.m_v).dot(d);
    if (approach < 0) {
      na.m_v -= d * (approach * wa / (wa + wb));
      nb.m_v += d * (approach * wb / (wa + wb));
    }
  };
  constexpr std::int64_t one_x = std::int64_t(1) << 42, one_y = std::int64_t(1) << 21, one_z = 1;
  std::vector<std::int64_t> forward;
  for (int d0 = -1; d0 <= 1; ++d0)
    for (int d1 = -1; d1 <= 1; ++d1)
      for (int d2 = -1; d2 <= 1; ++d2) {
        const std::int64_t off = d0 * one_x + d1 * one_y + d2 * one_z;
        if (off > 0) forward.push_back(off);
      }
  for (const auto& [key, range] : cells) {
    for (std::size_t a = range.first; a < range.second; ++a)
      for (std::size_t b = a + 1; b < range.second; ++b) separate(refs[a], refs[b]);
    for (const std::int64_t off : forward) {
      auto it = std::lower_bound(cells.begin(), cells.end(), key + off, [](const auto& c, std::int64_t k) { return c.first < k; });
      if (it == cells.end() || it->first != key + off) continue;
      for (std::size_t a = range.first; a < range.second; ++a)
        for (std::size_t b = it->second.first; b < it->second.second; ++b) separate(refs[a], refs[b]);
    }
  }
}

bool World::Impl::touches_static(btCollisionObject* obj, std::string* name) {
  struct Callback : btCollisionWorld::ContactResultCallback {
    bool hit = false;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      if (cp.getDistance() < btScalar(-0.0005)) hit = true;
      return 0;
    }
  };
  btVector3 lo, hi;
  obj->getCollisionShape()->getAabb(obj->getWorldTransform(), lo, hi);
  for (auto& s : statics) {
    btVector3 slo, shi;
    s->body->getAabb(slo, shi);
    if (lo.x() > shi.x() || hi.x() < slo.x() || lo.y() > shi.y() || hi.y() < slo.y() || lo.z() > shi.z() || hi.z() < slo.z()) continue;
    Callback cb;
    world->contactPairTest(obj, s->body.get(), cb);
    if (cb.hit) {
      if (name) *name = s->name;
      return true;
    }
  }
  return false;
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

// Holding a node: zero inverse mass and moved by hand. Not setMass(): it flags the body for
// updateConstants(), which resets every link's rest length to its current (stretched) length.
void hold_node(btSoftBody* b, int node) {
  b->m_nodes[node].m_im = 0;
  b->updateLinkConstants();
}
void release_node(btSoftBody* b, int node, btScalar mass) {
  b->m_nodes[node].m_im = mass > 0 ? 1 / mass : 0;
  b->updateLinkConstants();
}
void pin(btSoftBody* b, int node, const Eigen::Vector3d& x) {
  b->m_nodes[node].m_x = bt(x);
  b->m_nodes[node].m_q = bt(x);
  b->m_nodes[node].m_v.setZero();
}

double lerp(double a, double b, double s) { return a + (b - a) * std::clamp(s, 0.0, 1.0); }
}  // namespace

// ---------------------------------------------------------------- generation
namespace {
struct Rng {
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(engine); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(engine); }
  std::mt19937_64 engine;
};

double fraction_outside_bin(const BinGeometry& b, const std::vector<Eigen::Vector3d>& nodes) {
  int out = 0;
  const Eigen::Isometry3d X_BW = b.X_WB.inverse();
  for (const auto& p : nodes) {
    const Eigen::Vector3d q = X_BW * p;
    if (std::abs(q.x()) > b.inner_length_m / 2 + 0.005 || std::abs(q.y()) > b.inner_width_m / 2 + 0.005 || p.z() > b.rim_z + 0.01) ++out;
  }
  return nodes.empty() ? 0.0 : static_cast<double>(out) / static_cast<double>(nodes.size());
}

std::vector<Eigen::Vector3d> nodes_of(const btSoftBody* b) {
  std::vector<Eigen::Vector3d> n(static_cast<std::size_t>(b->m_nodes.size()));
  for (int i = 0; i < b->m_nodes.size(); ++i) n[static_cast<std::size_t>(i)] = eig(b->m_nodes[i].m_x);
  return n;
}

int steps_for(double seconds) { return static_cast<int>(std::lround(seconds / World::kStep)); }

// A new cloth hanging vertically from node `held`, pinned at `hold` (local x down, local y along
// `across`), left to hang `seconds` with generation damping. Returns the body (node still held)
// and the node's mass, to give back on release.
btSoftBody* hang_cloth(World::Impl& w, const ClothKind& kind, int held, const Eigen::Vector3d& across, const Eigen::Vector3d& hold,
                       double seconds, btScalar* held_mass) {
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = -Eigen::Vector3d::UnitZ();
  X.linear().col(1) = across.normalized();
  X.linear().col(2) = X.linear().col(0).cross(X.linear().col(1));
  const Eigen::Vector2d rest_h(-kind.length_m / 2 + (held % rx) * 0.01, -kind.width_m / 2 + (held / rx) * 0.01);
  X.translation() = hold - X.linear() * Eigen::Vector3d(rest_h.x(), rest_h.y(), 0);
  btSoftBody* b = w.add_cloth(kind, X).body;
  *held_mass = b->getMass(held);
  w.set_damping(0.08);
  hold_node(b, held);
  pin(b, held, hold);
  for (int s = 0; s < steps_for(seconds); ++s) w.step();
  return b;
}

// Drop one cloth into the bin, crumpled: hold it by a random node, gather three to six more
// random nodes into the "fist" around it while lowering it with a sideways wiggle (as a hand
// bunches a cloth), release at a random height (3-18 cm above the floor), settle. Real piles are
// crumpled with rounded ridges; a cloth hung by one node and laid down comes out as flat sheets
// with straight folds (docs/simulation.md, "Realism"). Returns false when more than 1% of its
// nodes end outside the bin.
bool drop_into_bin(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng) {
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(kind.width_m / 0.01)) + 1;
  const int held = rng.integer(0, ry - 1) * rx + rng.integer(0, rx - 1);
  const double psi = rng.uniform(-M_PI, M_PI);
  const Eigen::Vector3d hold_xy = bin.X_WB * Eigen::Vector3d(rng.uniform(-1, 1) * (bin.inner_length_m / 2 - 0.12),
                                                              rng.uniform(-1, 1) * (bin.inner_width_m / 2 - 0.10), 0);
  const double start_z = bin.floor_top_z + 0.08 + kind.length_m;
  const Eigen::Vector3d hold0(hold_xy.x(), hold_xy.y(), start_z);
  btScalar node_mass = 0;
  btSoftBody* b = hang_cloth(w, kind, held, Eigen::Vector3d(std::cos(psi), std::sin(psi), 0), hold0, 0.4, &node_mass);
  struct Gathered { int node; Eigen::Vector3d from, offset; };
  std::vector<Gathered> fist;
  const int gather = rng.integer(3, 6);
  for (int k = 0; k < gather; ++k) {
    const int n = rng.integer(0, ry - 1) * rx + rng.integer(0, rx - 1);
    if (n == held || std::any_of(fist.begin(), fist.end(), [&](const Gathered& g) { return g.node == n; })) continue;
    const Eigen::Vector3d off(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.08, 0.0));
    fist.push_back({n, eig(b->m_nodes[n].m_x), off});
    hold_node(b, n);
  }
  const double wiggle = rng.uniform(0.03, 0.08), freq = rng.uniform(0.8, 1.6), dir = rng.uniform(-M_PI, M_PI);
  const double end_z = bin.floor_top_z + rng.uniform(0.03, 0.18);
  const int lower = steps_for(1.0);
  for (int s = 0; s < lower; ++s) {
    const double u = static_cast<double>(s + 1) / lower;
    const double side = wiggle * std::sin(2 * M_PI * freq * u * 1.0);
    const Eigen::Vector3d p = hold0 + Eigen::Vector3d(side * std::cos(dir), side * std::sin(dir), 0) +
                              Eigen::Vector3d(0, 0, lerp(start_z, end_z, u) - start_z);
    pin(b, held, p);
    for (const auto& g : fist) pin(b, g.node, g.from + (p + g.offset - g.from) * std::min(1.0, u / 0.4));
    w.step();
  }
  for (const auto& g : fist) release_node(b, g.node, node_mass);
  release_node(b, held, node_mass);
  w.set_damping(0.01);
  for (int s = 0; s < steps_for(1.5); ++s) w.step();
  return fraction_outside_bin(bin, nodes_of(b)) <= 0.01;
}

// A cloth laid flat across one wall of the bin, above the pile, with 30-50% of its length beyond
// the wall's outer face, then let go: the inside part falls onto the pile, the rest drapes over
// the rim and hangs outside (down to the ground for long clothes). True when it stays across the
// rim: at least 8% of its nodes outside the bin and at least 40% inside.
bool drape_over_rim(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng) {
  const int side = rng.integer(0, 3);
  const double half_l = bin.inner_length_m / 2, half_w = bin.inner_width_m / 2;
  // Outward wall normal and the wall's half length, in the bin frame.
  const Eigen::Vector3d out = (side < 2 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()) * (side % 2 == 0 ? 1.0 : -1.0);
  const double to_wall = side < 2 ? half_l : half_w, along_half = side < 2 ? half_w : half_l;
  const Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(out);
  double top = bin.rim_z;
  for (const auto& c : w.cloths)
    for (const auto& p : nodes_of(c.body)) top = std::max(top, p.z());
  const double outside = rng.uniform(0.30, 0.50) * kind.length_m;
  const double wall_outer = to_wall + bin.wall_m;
  const Eigen::Vector3d centre_B = out * (wall_outer + outside - kind.length_m / 2) +
                                   along * rng.uniform(-1, 1) * std::max(0.0, along_half - kind.width_m / 2 - 0.02);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = bin.X_WB.linear() * out;
  X.linear().col(1) = bin.X_WB.linear() * along;
  X.linear().col(2) = Eigen::Vector3d::UnitZ();
  X.translation() = bin.X_WB * centre_B;
  X.translation().z() = top + 0.03;
  btSoftBody* b = w.add_cloth(kind, X).body;
  w.set_damping(0.08);
  for (int s = 0; s < steps_for(1.2); ++s) w.step();
  w.set_damping(0.01);
  for (int s = 0; s < steps_for(1.5); ++s) w.step();
  const double f = fraction_outside_bin(bin, nodes_of(b));
  return f >= 0.08 && f <= 0.60;
}

// One cloth spread flat just above the floor, centred with a random offset and yaw, its two short
// edges pushed toward each other by 0-2 cm so that it settles with low waves, as a last cloth
// left lying in a bin does. True when it stays inside the bin.
bool spread_in_bin(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng) {
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(kind.width_m / 0.01)) + 1;
  // Yaw: along the bin's long side, +-20 deg, so the cloth fits the floor.
  const double yaw = rng.uniform(-0.35, 0.35) + (kind.length_m < kind.width_m ? M_PI / 2 : 0.0);
  Eigen::Isometry3d X = bin.X_WB;
  X.linear() = bin.X_WB.linear() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = bin.X_WB * Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), 0);
  X.translation().z() = bin.floor_top_z + 0.012;
  btSoftBody* b = w.add_cloth(kind, X).body;
  const btScalar node_mass = b->getMass(0);
  const double push = rng.uniform(0.0, 0.01);
  std::vector<std::pair<int, Eigen::Vector3d>> edge;
  for (int iy = 0; iy < ry; ++iy)
    for (int ix : {0, rx - 1}) {
      const int n = iy * rx + ix;
      edge.emplace_back(n, eig(b->m_nodes[n].m_x));
      hold_node(b, n);
    }
  const Eigen::Vector3d axis = X.linear().col(0);
  w.set_damping(0.08);
  const int steps = steps_for(0.6);
  for (int s = 0; s < steps; ++s) {
    const double u = static_cast<double>(s + 1) / steps;
    for (const auto& [n, from] : edge) {
      const double sign = (X.inverse() * from).x() < 0 ? 1.0 : -1.0;
      pin(b, n, from + sign * push * u * axis - Eigen::Vector3d(0, 0, 0.006 * u));
    }
    w.step();
  }
  for (const auto& [n, from] : edge) release_node(b, n, node_mass);
  w.set_damping(0.01);
  for (int s = 0; s < steps_for(1.5); ++s) w.step();
  return fraction_outside_bin(bin, nodes_of(b)) <= 0.01;
}

// Load a cloth into the drum the way a robot might leave it: held by a short edge or a corner,
// carried through the door ring to a random depth, released; the rest hangs over the ring's lip.
bool load_into_drum(World::Impl& w, const ClothKind& kind, const MachineGeometry& m, Rng& rng, double& depth_bias, std::string* why,
                    double fixed_depth = -1.0) {
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(kind.width_m / 0.01)) + 1;
  // Held by the middle of a short edge (the rest hangs out as a wide sheet) or by a corner (it
  // gathers into a rounded strip, as in the real recording drum/hanging_1).
  const bool by_corner = rng.uniform(0, 1) < 0.5;
  const int held = by_corner ? (rng.uniform(0, 1) < 0.5 ? 0 : (ry - 1) * rx) : (ry / 2) * rx;
  const Eigen::Vector3d O = m.opening_centre_W;
  const Eigen::Vector3d hold0 = O + Eigen::Vector3d(rng.uniform(-0.03, 0.03), 0.15, 0) +
                                Eigen::Vector3d(0, 0, std::max(0.12, kind.length_m + 0.03 - O.z()));
  btScalar node_mass = 0;
  btSoftBody* b = hang_cloth(w, kind, held, Eigen::Vector3d::UnitX(), hold0, 0.3, &node_mass);
  // The insertion depth adapts to the last failure: deeper after a cloth slid out, shallower
  // after one went in whole.
  // A robot's load (an episode) goes to the depth it was told, give or take where it holds.
  const double depth = fixed_depth >= 0 ? std::clamp(fixed_depth + rng.uniform(-0.03, 0.03), 0.0, 0.36)
                                        : std::clamp(rng.uniform(0.10, 0.26) + depth_bias, 0.03, 0.36);
  const Eigen::Vector3d p1 = O + Eigen::Vector3d(rng.uniform(-0.04, 0.04), 0.10, rng.uniform(-0.02, 0.04));
  const Eigen::Vector3d p2 = O + Eigen::Vector3d(rng.uniform(-0.05, 0.05), -m.panel_thickness_m - depth, -0.06);
  Eigen::Vector3d p3 = p2;
  p3.z() = O.z() - m.drum_radius_m + 0.04;
  auto move = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& bpos, double seconds) {
    const int n = steps_for(seconds);
    for (int s = 0; s < n; ++s) {
      pin(b, held, a + (bpos - a) * (static_cast<double>(s + 1) / n));
      w.step();
    }
  };
  // While it is carried in, the cloth slides over the lip almost without friction, as a
  // gathered cloth would; with the settle friction (0.8) it catches on the panel and only the
  // held node goes in.
  b->m_cfg.kDF = btScalar(0.05);
  move(hold0, p1, 0.4);
  move(p1, p2, 1.2);
  move(p2, p3, 0.4);
  b->m_cfg.kDF = btScalar(0.8);
  release_node(b, held, node_mass);
  w.set_damping(0.02);
  for (int s = 0; s < steps_for(2.0); ++s) w.step();
  const auto nodes = nodes_of(b);
  const double inside = fraction_inside_drum(m, nodes), out = fraction_hanging_out(m, nodes);
  if (why) *why = std::to_string(static_cast<int>(100 * inside)) + "% inside the drum, " + std::to_string(static_cast<int>(100 * out)) +
                  "% hanging out of the door ring (need >= 15% and >= 10%)";
  if (inside < 0.15) depth_bias += 0.05;
  else if (out < 0.10) depth_bias -= 0.05;
  return inside >= 0.15 && out >= 0.10;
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

double fraction_above(const std::vector<Eigen::Vector3d>& nodes, double z) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) { return p.z() > z; });
  return static_cast<double>(n) / static_cast<double>(nodes.size());
}

double fraction_inside_drum(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) {
    return (p - m.opening_centre_W).dot(m.front_normal_W) < -m.panel_thickness_m;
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

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;
const Truth& World::truth() const { return impl_->truth; }

void World::step(int steps) {
  for (int i = 0; i < steps; ++i) impl_->step();
}

std::vector<std::vector<Eigen::Vector3d>> World::cloth_nodes() const {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const auto& c : impl_->cloths) out.push_back(nodes_of(c.body));
  return out;
}

std::vector<Mesh> World::meshes() const {
  std::vector<Mesh> out = impl_->static_meshes;
  for (std::size_t i = 0; i < impl_->cloths.size(); ++i) {
    const auto& c = impl_->cloths[i];
    out.push_back({"cloth_" + std::to_string(i) + "_" + c.kind.name, nodes_of(c.body), c.triangles, c.kind.albedo});
  }
  return out;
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
      if (!ok) throw Error("scene " + spec.id() + ": the " + name + " did not settle in place after " + std::to_string(max_attempts) + " drops" +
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
    c.body->updateBounds();
    c.body->updateNormals();
  }
  return std::unique_ptr<World>(new World(std::move(w)));
}

double carry_cloth_into_drum(World::Impl& w, const ClothKind& kind, double depth_m, std::uint64_t seed) {
  if (!w.truth.machine) throw Error("carry_cloth_into_drum: the scene has no machine");
  Rng rng(seed * 0xA24BAED4963EE407ull + 0x10AD);
  double bias = 0;
  load_into_drum(w, kind, *w.truth.machine, rng, bias, nullptr, depth_m);
  return 0.3 + 0.4 + 1.2 + 0.4 + 2.0;  // hang, to the ring, in, down, settle (load_into_drum)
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

void remember_scene(std::shared_ptr<const Truth> truth) {
  std::lock_guard<std::mutex> lock(cache_mutex);
  insert(std::move(truth));
}

std::shared_ptr<const Truth> cached_scene(const SceneSpec& spec) {
  if (auto t = find_scene(spec.id())) return t;
  if (!spec.state.empty())
    throw Error("scene " + spec.id() + " was changed by an episode (grasps, loads) and cannot be regenerated from its id; "
                "read it from the folder the episode saved it to");
  auto world = World::generate(spec);
  auto t = std::make_shared<const Truth>(world->truth());
  remember_scene(t);
  return t;
}

}  // namespace crease::sim
