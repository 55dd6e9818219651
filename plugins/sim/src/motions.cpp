// Cloth motions of scene generation, shared with episodes: crumpled drops into the bin, a cloth
// laid over the rim or spread flat, a cloth carried into the drum. Settings: ../shared/docs/simulation.md.
#include "world_impl.hpp"

#include <crease/error.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace crease::sim {

// The share of generated hanging scenes whose cloth hangs out as a rope (gather_into_rope).
constexpr double kRopeShare = 2.0 / 3.0;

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

// ---------------------------------------------------------------- generation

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

// A hanging cloth bunched into a rope, as a cloth taken from a pile and carried by one point
// hangs (drum/hanging_1: a strip ~5 cm wide below the lip): every third node across, every 6 cm
// along, is drawn over 0.5 s to within 1.5 cm of the vertical line through the hold, at its own
// height; the shape is then made the cloth's set (its bending links rest in it), because Bullet's
// bending links would otherwise unfold the pleats within a second, where real cloth keeps them by
// friction between its layers (docs/simulation.md, "A hanging rope").
void gather_into_rope(World::Impl& w, World::Impl::ClothBody& c, const Eigen::Vector3d& hold, Rng& rng) {
  btSoftBody* b = c.body;
  const int rx = static_cast<int>(std::lround(c.kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(c.kind.width_m / 0.01)) + 1;
  std::vector<std::tuple<int, Eigen::Vector3d, Eigen::Vector3d>> drawn;  // node, from, to
  std::vector<btScalar> masses;
  for (int ix = 0; ix < rx; ix += 6)
    for (int iy = 0; iy < ry; iy += 3) {
      const int n = iy * rx + ix;
      if (b->m_nodes[n].m_im == 0) continue;  // the held node
      const Eigen::Vector3d from = eig(b->m_nodes[n].m_x);
      const double r = 0.015 * std::sqrt(rng.uniform(0, 1)), a = rng.uniform(-M_PI, M_PI);
      drawn.emplace_back(n, from, Eigen::Vector3d(hold.x() + r * std::cos(a), hold.y() + r * std::sin(a), from.z()));
      masses.push_back(b->getMass(n));
      hold_node(b, n);
    }
  const int steps = steps_for(0.5);
  for (int s = 0; s < steps; ++s) {
    const double u = static_cast<double>(s + 1) / steps;
    for (const auto& [n, from, to] : drawn) pin(b, n, from + (to - from) * u);
    w.step();
  }
  w.set_cloth(c, nodes_of(b));
  for (std::size_t i = 0; i < drawn.size(); ++i) release_node(b, std::get<0>(drawn[i]), masses[i]);
  for (int s = 0; s < steps_for(0.3); ++s) w.step();
}

// Load a cloth into the drum the way a robot might leave it: held by a short edge or a corner,
// carried through the door ring to a random depth, released; the rest hangs over the ring's lip.
// `feed_m` > 0 (a robot's load only): at depth the hand rises that far inside the drum before it
// lets go, drawing the part that trails over the lip in after it (the cloth inside then reaches
// from the lip down to the drum's floor and up to the hand, not only across to it).
bool load_into_drum(World::Impl& w, const ClothKind& kind, const MachineGeometry& m, Rng& rng, double& depth_bias, std::string* why,
                    double fixed_depth, int held_override, double feed_m, double* simulated_s) {
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(kind.width_m / 0.01)) + 1;
  // Held by the middle of a short edge (the rest hangs out as a wide sheet) or by a corner (it
  // gathers into a rounded strip, as in the real recording drum/hanging_1).
  const bool by_corner = rng.uniform(0, 1) < 0.5;
  const int drawn = by_corner ? (rng.uniform(0, 1) < 0.5 ? 0 : (ry - 1) * rx) : (ry / 2) * rx;
  const int held = held_override >= 0 && held_override < rx * ry ? held_override : drawn;
  const Eigen::Vector3d O = m.opening_centre_W;
  const Eigen::Vector3d hold0 = O + Eigen::Vector3d(rng.uniform(-0.03, 0.03), 0.15, 0) +
                                Eigen::Vector3d(0, 0, std::max(0.12, kind.length_m + 0.03 - O.z()));
  btScalar node_mass = 0;
  // Held anywhere but an edge, the sheet folds over the grasp: give it longer to hang down.
  btSoftBody* b = hang_cloth(w, kind, held, Eigen::Vector3d::UnitX(), hold0, held == drawn ? 0.3 : 0.6, &node_mass);
  // A generated scene's cloth hangs out as a rope (hanging_1) or, one in three, as a sheet.
  if (fixed_depth < 0 && rng.uniform(0, 1) < kRopeShare) gather_into_rope(w, w.cloths.back(), hold0, rng);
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
  double seconds = 0.4 + 1.2;
  if (feed_m > 0) {
    // Up the back of the drum, at most to 6 cm under its top, at 0.25 m/s; let go there.
    Eigen::Vector3d p4 = p2;
    p4.z() = std::min(p2.z() + feed_m, O.z() + m.drum_radius_m - 0.06);
    const double rise_s = std::max(0.2, (p4.z() - p2.z()) / 0.25);
    move(p2, p4, rise_s);
    seconds += rise_s;
  } else {
    move(p2, p3, 0.4);
    seconds += 0.4;
  }
  b->m_cfg.kDF = btScalar(0.8);
  release_node(b, held, node_mass);
  w.set_damping(0.02);
  for (int s = 0; s < steps_for(2.0); ++s) w.step();
  if (simulated_s) *simulated_s = seconds + 2.0;
  const auto nodes = nodes_of(b);
  const double inside = fraction_inside_drum(m, nodes), out = fraction_hanging_out(m, nodes);
  if (why) *why = std::to_string(static_cast<int>(100 * inside)) + "% inside the drum, " + std::to_string(static_cast<int>(100 * out)) +
                  "% hanging out of the door ring (need >= 15% and >= 10%)";
  if (inside < 0.15) depth_bias += 0.05;
  else if (out < 0.10) depth_bias -= 0.05;
  return inside >= 0.15 && out >= 0.10;
}

double carry_cloth_into_drum(World::Impl& w, const ClothKind& kind, double depth_m, std::uint64_t seed, int held_node, double feed_m) {
  if (!w.truth.machine) throw Error("carry_cloth_into_drum: the scene has no machine");
  Rng rng(seed * 0xA24BAED4963EE407ull + 0x10AD);
  double bias = 0, seconds = 0;
  load_into_drum(w, kind, *w.truth.machine, rng, bias, nullptr, depth_m, held_node, feed_m, &seconds);
  return (held_node >= 0 ? 0.6 : 0.3) + seconds;  // hang, then the carry and the settle (load_into_drum)
}

double carry_cloth_along(World::Impl& w, const ClothKind& kind, const std::vector<Eigen::Vector3d>& tip_path_W, double path_dt_s,
                         int held_node) {
  if (!w.truth.machine) throw Error("carry_cloth_along: the scene has no machine");
  if (tip_path_W.size() < 2 || !(path_dt_s > 0)) throw Error("carry_cloth_along: need a path of at least two points and a positive period");
  const MachineGeometry& m = *w.truth.machine;
  const int rx = static_cast<int>(std::lround(kind.length_m / 0.01)) + 1, ry = static_cast<int>(std::lround(kind.width_m / 0.01)) + 1;
  const int edge = (ry / 2) * rx;
  const int held = held_node >= 0 && held_node < rx * ry ? held_node : edge;
  btScalar node_mass = 0;
  // Hanging across the machine's front (its x axis), as the scripted load; held anywhere but an
  // edge the sheet folds over the grasp and takes longer to hang down.
  btSoftBody* b = hang_cloth(w, kind, held, m.X_WM.linear().col(0), tip_path_W.front(), held == edge ? 0.3 : 0.6, &node_mass);
  // Carried with the low friction of a gathered cloth sliding over the lip (load_into_drum).
  b->m_cfg.kDF = btScalar(0.05);
  const double duration = path_dt_s * static_cast<double>(tip_path_W.size() - 1);
  for (double t = World::kStep; t <= duration + 1e-9; t += World::kStep) {
    const double u = t / path_dt_s;
    const std::size_t k = std::min(tip_path_W.size() - 2, static_cast<std::size_t>(u));
    const double f = std::min(1.0, u - static_cast<double>(k));
    pin(b, held, tip_path_W[k] + f * (tip_path_W[k + 1] - tip_path_W[k]));
    w.step();
  }
  b->m_cfg.kDF = btScalar(0.8);
  release_node(b, held, node_mass);
  w.set_damping(0.02);
  for (int s = 0; s < steps_for(2.0); ++s) w.step();
  return (held == edge ? 0.3 : 0.6) + duration + 2.0;
}

}  // namespace crease::sim
