#pragma once
// The door ring check, shared by the recovery selectors: the ring (gasket and hinge ring) stands
// proud of the machine front around the opening, so a finger that comes down along the front's
// normal over it lands on its face, short of the cloth, and the jaws close on nothing ("finger
// collision with door_ring before closing" in the judge). As the bin's wall check
// (highest_above_floor) keeps the open jaws off the rim, this keeps them off the ring.
#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/types.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <string>

namespace crease::selectors {

/// The ring check's parameters (crease/param_struct.hpp), declared once for every selector that
/// has it. The defaults: the Baxter's open jaws (7 cm gap, 1 cm fingers, 2 cm pads) and the
/// simulated machine's ring (a 1.5 cm wall of 12 staves, its corners 0.6 cm further out).
struct RingParams {
  bool avoid_ring = true;
  double jaw_reach = 0.045, finger_thickness = 0.01, pad_width = 0.02, ring_wall = 0.02, ring_margin = 0.005;
  template <class A>
  void describe(A& a) {
    a.boolean("avoid_ring", avoid_ring,
              "beyond the paper: keep the open jaws off the door ring's face (a finger coming down along the front's "
              "normal onto the ring stops short of the cloth)");
    a.real("jaw_reach", jaw_reach, "m", 0.005, 0.2, "the open jaws' outer faces, this far either side of the target along the closing axis");
    a.real("finger_thickness", finger_thickness, "m", 0.001, 0.05, "each finger's thickness along the closing axis");
    a.real("pad_width", pad_width, "m", 0.001, 0.1, "each finger's width along the sliding axis");
    a.real("ring_wall", ring_wall, "m", 0.0, 0.2, "the ring's face reaches this far out from the opening's edge");
    a.real("ring_margin", ring_margin, "m", 0.0, 0.05, "a finger this close to the ring's face, inside or outside it, counts as on it");
  }
};

/// The door opening as the ring check sees it: centre, radius and the front's normal (camera frame).
struct DoorRing {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
  double radius = 0;
  /// Distance from the drum axis, in the front's plane.
  double radial(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - centre;
    return (d - d.dot(normal) * normal).norm();
  }
  /// The unit direction away from the drum axis, in the front's plane (NaN on the axis).
  Eigen::Vector3d radial_direction(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - centre, r = d - d.dot(normal) * normal;
    return r.norm() > 1e-9 ? Eigen::Vector3d(r / r.norm()) : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
};

/// The ring of the opening's edge polygon (drum_registration's `opening`): its centroid, mean
/// radius and the normal of its plane, turned toward `toward` (any vector pointing out of the front).
inline DoorRing door_ring(const Polygon& opening, const Eigen::Vector3d& toward) {
  if (opening.vertices.size() < 3)
    throw Error("door ring: the opening polygon has " + std::to_string(opening.vertices.size()) + " vertices; needs 3 or more");
  DoorRing r;
  for (const auto& v : opening.vertices) r.centre += v;
  r.centre /= static_cast<double>(opening.vertices.size());
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < opening.vertices.size(); ++i) {
    const auto& a = opening.vertices[i];
    const auto& b = opening.vertices[(i + 1) % opening.vertices.size()];
    n += (a - r.centre).cross(b - r.centre);
    r.radius += (a - r.centre).norm();
  }
  r.radius /= static_cast<double>(opening.vertices.size());
  if (n.norm() < 1e-12) throw Error("door ring: the opening polygon is degenerate (its vertices lie on a line)");
  r.normal = n.normalized();
  if (r.normal.dot(toward) < 0) r.normal = -r.normal;
  return r;
}

/// True when, approached within 45 deg of the front's normal, either open finger's footprint
/// (jaw_reach - finger_thickness to jaw_reach along the closing axis, pad_width across) comes
/// within ring_margin of the ring's face: ring_wall wide, from the opening's edge outward.
/// Grasps from inside the opening, tilted down onto the lip (over_the_lip), are not its case.
inline bool lands_on_ring(const DoorRing& ring, const GraspPose& g, const RingParams& p) {
  if (g.approach_axis().dot(-ring.normal) < std::cos(M_PI / 4)) return false;
  const Eigen::Vector3d c = g.closing_axis(), s = g.sliding_axis();
  for (const double side : {-1.0, 1.0})
    for (const double along : {p.jaw_reach - p.finger_thickness, p.jaw_reach - p.finger_thickness / 2, p.jaw_reach})
      for (const double across : {-p.pad_width / 2, 0.0, p.pad_width / 2}) {
        const double r = ring.radial(g.position + side * along * c + across * s);
        if (r > ring.radius - p.ring_margin && r < ring.radius + p.ring_wall + p.ring_margin) return true;
      }
  return false;
}

}  // namespace crease::selectors
