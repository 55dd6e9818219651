// The washing machine's solid parts as an analytic shape, and how a cloth node that got into
// them gets out. Bullet's soft-rigid contact resolves each node against each convex piece on its
// own, from the piece's signed distance: a node pressed more than half way into the 20 mm front
// panel (a 5 N press on a flap, a hanging shirt dragged over the lip) leaves by whichever face is
// nearer, often the back one, and below the drum there was nothing behind the panel: in the
// loop's door scenes of seeds 341-360 a third of the shirts had nodes inside the panel, and in two
// episodes the whole shirt ended up on the ground under the drum, counted as inside it
// (docs/09, "The machine leaked"). The machine is a known shape, so the world keeps cloth out of
// it after each step (World::Impl::keep_cloth_out_of_machine) rather than hoping for thicker
// convex pieces, which the drum's front annulus (2 cm of panel in front of the drum) cannot have.
#include "world_impl.hpp"

#include <algorithm>
#include <cmath>

namespace crease::sim {
namespace {

// Machine-local coordinates: u lateral, y out of the front (the outward normal), w up; origin
// the opening centre on the front face.
struct Local {
  double u, y, w;
  double radial() const { return std::hypot(u, w); }
};

Local to_local(const MachineGeometry& m, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = m.X_WM.linear().transpose() * (p - m.opening_centre_W);
  return {d.x(), d.y(), d.z()};
}

Eigen::Vector3d to_world(const MachineGeometry& m, const Local& l) {
  return m.opening_centre_W + m.X_WM.linear() * Eigen::Vector3d(l.u, l.y, l.w);
}

double back_of_cabinet(const MachineGeometry& m) { return -(m.panel_thickness_m + m.drum_depth_m + m.drum_wall_m); }

bool in_cabinet_box(const MachineGeometry& m, const Local& l) {
  return std::abs(l.u) < m.cabinet_half_width_m && l.w > m.cabinet_bottom_m && l.w < m.cabinet_top_m && l.y < 0 && l.y > back_of_cabinet(m);
}

// The open spaces inside the cabinet's box: the hole through the panel and the drum.
bool in_opening(const MachineGeometry& m, const Local& l) {
  return l.y >= -m.panel_thickness_m && l.radial() < m.opening_radius_m;
}
bool in_drum(const MachineGeometry& m, const Local& l) {
  return l.y < -m.panel_thickness_m && l.y > -(m.panel_thickness_m + m.drum_depth_m) && l.radial() < m.drum_radius_m;
}

bool in_ring(const MachineGeometry& m, const Local& l) {
  const double r = l.radial();
  return l.y >= 0 && l.y < m.lip_depth_m && r > m.opening_radius_m && r < m.opening_radius_m + m.door_ring_wall_m;
}

// A point on the radial line of `l` at radius `r`, at the same u/w direction.
Local at_radius(const Local& l, double r) {
  const double now = l.radial();
  if (now < 1e-9) return {0.0, l.y, -r};
  return {l.u * r / now, l.y, l.w * r / now};
}

}  // namespace

bool inside_machine_solid(const MachineGeometry& m, const Eigen::Vector3d& p) {
  const Local l = to_local(m, p);
  if (in_ring(m, l)) return true;
  return in_cabinet_box(m, l) && !in_opening(m, l) && !in_drum(m, l);
}

double fraction_in_machine_solid(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes, double deeper_than_m) {
  if (nodes.empty()) return 0;
  const auto n = std::count_if(nodes.begin(), nodes.end(), [&](const Eigen::Vector3d& p) {
    return inside_machine_solid(m, p) && machine_solid_depth(m, p) >= deeper_than_m;
  });
  return static_cast<double>(n) / static_cast<double>(nodes.size());
}

double machine_solid_depth(const MachineGeometry& m, const Eigen::Vector3d& p) {
  if (!inside_machine_solid(m, p)) return 0;
  const Eigen::Vector3d out = machine_solid_exit(m, p, p, 1e-6);
  return (out - p).norm();
}

Eigen::Vector3d machine_solid_exit(const MachineGeometry& m, const Eigen::Vector3d& p, const Eigen::Vector3d& from, double margin) {
  const Local l = to_local(m, p);
  std::vector<Local> exits;
  if (in_ring(m, l)) {
    exits.push_back(at_radius(l, m.opening_radius_m - margin));
    exits.push_back(at_radius(l, m.opening_radius_m + m.door_ring_wall_m + margin));
    exits.push_back({l.u, m.lip_depth_m + margin, l.w});
  } else {
    const double t = m.panel_thickness_m, back = back_of_cabinet(m);
    exits.push_back({l.u, margin, l.w});  // out of the front face
    if (l.y >= -t) exits.push_back(at_radius(l, m.opening_radius_m - margin));  // into the hole
    if (l.y < -t && l.y > -(t + m.drum_depth_m)) exits.push_back(at_radius(l, m.drum_radius_m - margin));  // into the drum
    if (l.y >= -t && l.radial() < m.drum_radius_m) exits.push_back({l.u, -t - margin, l.w});  // through the panel into the drum
    if (l.y <= -(t + m.drum_depth_m) && l.radial() < m.drum_radius_m) exits.push_back({l.u, -(t + m.drum_depth_m) + margin, l.w});  // off the back plate
    exits.push_back({std::copysign(m.cabinet_half_width_m + margin, l.u), l.y, l.w});  // out of a side
    exits.push_back({l.u, l.y, m.cabinet_top_m + margin});
    exits.push_back({l.u, back - margin, l.w});
  }
  // The exit nearest where the node came from (the side it entered by); for a node that was
  // already inside (a restored scene), the nearest to where it is.
  const Eigen::Vector3d ref = inside_machine_solid(m, from) ? p : from;
  Eigen::Vector3d best = p;
  double best_d = 1e18;
  for (const auto& e : exits) {
    const Eigen::Vector3d x = to_world(m, e);
    if (inside_machine_solid(m, x)) continue;
    const double d = (x - ref).squaredNorm();
    if (d < best_d) best_d = d, best = x;
  }
  return best;
}

}  // namespace crease::sim
