// The Bullet world behind crease::sim::World: static bodies, kinematic fingers, cloth soft
// bodies with crease's own thickness constraint, stepping. Settings: ../shared/docs/simulation.md.
#include "world_impl.hpp"

#include <crease/error.hpp>

#include <algorithm>
#include <cstdlib>
#include <cmath>

namespace crease::sim {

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
  set_sdf_voxel(0.004);  // the 0.25 m default leaks through thin parts
}

void World::Impl::set_sdf_voxel(double voxel_m) {
  world->getWorldInfo().m_sparsesdf.setDefaultVoxelsz(btScalar(voxel_m));
  world->getWorldInfo().m_sparsesdf.Reset();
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
  ci.m_friction = btScalar(kRigidFriction);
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
  ci.m_friction = btScalar(kRigidFriction);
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
  constexpr double spacing = kClothNodeSpacing;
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

void World::Impl::set_cloth(ClothBody& c, const std::vector<Eigen::Vector3d>& shape) {
  btSoftBody* b = c.body;
  if (static_cast<int>(shape.size()) != b->m_nodes.size())
    throw Error("set_cloth: a " + c.kind.name + " has " + std::to_string(b->m_nodes.size()) + " nodes, the set " + std::to_string(shape.size()));
  const btSoftBody::Node* base = &b->m_nodes[0];
  const btSoftBody::Material* stretch = b->m_materials[0];
  for (int i = 0; i < b->m_links.size(); ++i) {
    auto& l = b->m_links[i];
    if (l.m_material == stretch) continue;
    const auto n0 = static_cast<std::size_t>(l.m_n[0] - base), n1 = static_cast<std::size_t>(l.m_n[1] - base);
    l.m_rl = btScalar((shape[n0] - shape[n1]).norm());
    l.m_c1 = l.m_rl * l.m_rl;  // as btSoftBody::resetLinkRestLengths keeps it
  }
  c.set_shape = shape;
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
  keep_cloth_out_of_machine();
}

void World::Impl::keep_cloth_out_of_machine() {
  if (!truth.machine) return;
  const MachineGeometry& m = *truth.machine;
  constexpr double margin = 0.002;  // inside the cloth's 4 mm collision margin: Bullet's contact takes over from there
  for (auto& c : cloths) {
    // Coulomb friction on the velocity the correction removes, as Bullet's own contact would
    // apply it (the soft body's kDF times the machine's friction, world.cpp add_static_*).
    const double mu = c.body->m_cfg.kDF * kRigidFriction;
    for (int i = 0; i < c.body->m_nodes.size(); ++i) {
      auto& n = c.body->m_nodes[i];
      if (n.m_im <= 0 || n.m_battach) continue;  // held or anchored to a finger: moved by the hand
      const Eigen::Vector3d x(n.m_x.x(), n.m_x.y(), n.m_x.z());
      // Shallow nodes are Bullet's contact, with its friction: a node resting on the ring's
      // staves sits up to a few mm inside the analytic ring (a 12-gon through an 8 mm SDF).
      // Lifting those out each step left them no contact, and the lip held cloth like ice
      // (docs/09, "The lip was ice").
      if (machine_solid_depth(m, x) < kMachineContactTolerance_m) continue;
      const Eigen::Vector3d from(n.m_q.x(), n.m_q.y(), n.m_q.z());
      const Eigen::Vector3d out = machine_solid_exit(m, x, from, margin);
      const Eigen::Vector3d push = out - x;
      n.m_x = bt(out);
      if (push.norm() > 1e-9) {
        const btVector3 dir = bt(Eigen::Vector3d(push.normalized()));
        const btScalar into = n.m_v.dot(dir);
        if (into < 0) {
          n.m_v -= dir * into;
          const btVector3 slide = n.m_v - dir * n.m_v.dot(dir);
          const double speed = slide.length();
          if (speed > 1e-9) n.m_v -= slide * btScalar(std::min(1.0, mu * -into / speed));
        }
      }
      ++machine_escapes;
    }
  }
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


}  // namespace crease::sim
