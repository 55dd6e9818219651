// Selector `over_the_lip` (recovery fallback): cloth left lying in the door ring's bore, on its
// lip behind the ring's face, is grasped from inside the opening, the approach tilted from
// radially out (down onto the lower lip) toward the machine, the jaws closing along the lip.
// From the front (along the panel's normal) the open jaws straddle the flap, and one finger
// lands on the ring's face, short of the cloth lying 4-6 cm deeper (docs/05, section 6).
// Cloth out of place elsewhere (in front of the ring's face, outside the ring) comes first: its
// point nearest the camera is grasped from the front, as `nearest_to_camera` does; with none,
// the bore flap; with neither, nothing (or only the bore, `otherwise: nothing`). With the ring
// check (common/ring_check.hpp), the point grasped from the front is the nearest whose open jaws
// stay off the door ring's face: a sheet hanging from the lower lip is taken a little below it.
#include "common/region_pose.hpp"
#include "common/ring_check.hpp"

#include <algorithm>
#include <cmath>

using namespace crease;

namespace {
struct Params : selectors::RegionParams, selectors::RingParams {
  double lip_band = 0.03, face_margin = 0.005, min_radius_fraction = 0.5, approach_tilt = 60;
  int min_points = 10;
  std::string otherwise = "nearest_to_camera", jaws = "along_lip";
  bool turn_along_ring = true;
  template <class A>
  void describe(A& a) {
    RegionParams::describe(a);
    RingParams::describe(a);
    a.real("lip_band", lip_band, "m", 0.005, 0.2,
           "the ring's face is measured on the machine points this far outside the opening's edge (its height above the front)");
    a.real("face_margin", face_margin, "m", 0.0, 0.05, "cloth counts as in the bore this far behind the ring's face or more");
    a.real("min_radius_fraction", min_radius_fraction, "", 0.0, 1.0,
           "cloth nearer the drum axis than this fraction of the opening's radius is not on the lip (no radial direction)");
    a.real("approach_tilt", approach_tilt, "deg", 0.0, 80.0,
           "the approach turned this far from radially out toward the machine (0: straight down onto the lower lip; the "
           "arm's wrist then has to be inside the opening)");
    a.text("jaws", jaws, {"along_lip", "across_lip"},
           "along_lip: the jaws close along the lip (tangentially), gathering the flap between them; across_lip: they close "
           "across it, one finger nearer the machine");
    a.boolean("turn_along_ring", turn_along_ring,
              "with avoid_ring: a point whose jaws, as the cloth's shape turns them, land on the ring is tried again with "
              "them turned about the approach to close along the ring (side by side under its lip, both off it) before the "
              "next point; false: the next point");
    a.integer("min_points", min_points, 1, 100000,
              "fewer misplaced points in the bore are not a flap to grasp, fewer outside it not a part to grasp first");
    a.text("otherwise", otherwise, {"nearest_to_camera", "nothing"},
           "nearest_to_camera: cloth out of place outside the bore (at least min_points) is grasped first, at its point "
           "nearest the camera, from the front; nothing: only a bore flap is grasped, else the frame ends");
  }
};
}  // namespace

class OverTheLip final : public Stage {
 public:
  static PluginInfo info() {
    auto inputs = selectors::region_inputs();
    inputs.push_back(port<Polygon>("opening", "the door opening's edge on the machine front (drum_registration), camera frame"));
    return {"over_the_lip", PluginKind::selector,
            "Recovery fallback: cloth out of place outside the door ring's bore is grasped at its point nearest the camera, "
            "from the front; with none, a flap lying in the bore is grasped from inside the opening (approach tilted down "
            "onto the lip, jaws closing along it)",
            inputs, selectors::grasp_outputs(), param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "over_the_lip");
    const Cloud& c = r.cloud;
    const auto& edge = ctx.input<Polygon>("opening").vertices;
    if (edge.size() < 3) throw Error("over_the_lip: the opening polygon has " + std::to_string(edge.size()) + " vertices; needs 3 or more");
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    for (const auto& v : edge) o += v;
    o /= static_cast<double>(edge.size());
    double radius = 0;
    for (const auto& v : edge) radius += (v - o).norm();
    radius /= static_cast<double>(edge.size());
    const Eigen::Vector3d n = r.plane.normal.normalized();  // toward the camera
    auto radial = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d d = p - o;
      return Eigen::Vector3d(d - d.dot(n) * n);
    };
    // The ring's face: machine points (not cloth) just outside the opening's edge, their height
    // above the front. Without them (the ring unseen), any cloth inside the edge counts.
    std::vector<double> face;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i) || r.cloth[i]) continue;
      const Eigen::Vector3d p = c.points[i].cast<double>();
      const double rr = radial(p).norm();
      if (rr >= radius && rr <= radius + p_.lip_band) face.push_back(r.plane.signed_distance(p));
    }
    double face_height = std::numeric_limits<double>::infinity();
    if (face.size() >= 20) {
      const auto at = face.begin() + static_cast<std::ptrdiff_t>(face.size() * 9 / 10);
      std::nth_element(face.begin(), at, face.end());
      face_height = *at;
    }
    std::vector<std::size_t> bore, elsewhere;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!r.in_region(i) || !c.valid(i)) continue;
      const Eigen::Vector3d p = c.points[i].cast<double>();
      const double rr = radial(p).norm();
      if (rr > radius || r.height[i] > face_height - p_.face_margin) {
        elsewhere.push_back(i);
        continue;
      }
      if (rr < p_.min_radius_fraction * radius) continue;  // near the axis: not on the lip
      bore.push_back(i);
      mean += p;
    }
    const std::size_t enough = static_cast<std::size_t>(p_.min_points);
    // Cloth standing out of the bore is reached from the front without touching the ring (and
    // pulling it drags what lies in the bore along): it comes first.
    if (p_.otherwise == "nearest_to_camera" && elsewhere.size() >= enough) {
      std::sort(elsewhere.begin(), elsewhere.end(), [&](std::size_t a, std::size_t b) {
        return c.points[a].squaredNorm() < c.points[b].squaredNorm();
      });
      GraspPose g = selectors::region_pose(c, r.plane, r.height, r.cloth, elsewhere.front(), p_.neighbourhood_radius);
      if (p_.avoid_ring) {
        // The nearest point whose open jaws stay off the ring. Points farther from the ring's face
        // than the jaws reach are clear whichever way they close; the others are tried in order,
        // a bounded number of them (each pose is a pass over the cloud); none clear: the nearest.
        const selectors::DoorRing ring = selectors::door_ring(ctx.input<Polygon>("opening"), n);
        const double reach = p_.jaw_reach + p_.pad_width / 2 + p_.ring_margin;
        int tried = 0;
        for (const std::size_t i : elsewhere) {
          const double rr = ring.radial(c.points[i].cast<double>());
          const bool far = rr > ring.radius + p_.ring_wall + reach || rr < ring.radius - reach;
          if (!far && ++tried > 300) break;
          GraspPose cand = selectors::region_pose(c, r.plane, r.height, r.cloth, i, p_.neighbourhood_radius);
          if (far || !selectors::lands_on_ring(ring, cand, p_)) {
            g = cand;
            break;
          }
          // A sheet hanging from the lower lip, grasped closing up and down, puts the upper
          // finger on the ring; closing along the ring, the fingers stand side by side under it
          // and gather the sheet's width (on the drapes of seeds 417, 418, 430 and 436 the judge
          // pushed them in from 11 of 12 targets so, from none closing up and down; docs/05, section 10).
          const Eigen::Vector3d out = ring.radial_direction(cand.position);
          if (p_.turn_along_ring && out.allFinite()) {
            GraspPose turned = GraspPose::from_axes(cand.position, cand.approach_axis(), out);
            turned.height_above_floor_m = cand.height_above_floor_m;
            turned.score = cand.score;
            if (!selectors::lands_on_ring(ring, turned, p_)) {
              g = turned;
              break;
            }
          }
        }
      }
      selectors::draw_choice(ctx, c, g);
      ctx.output("grasp", g);
      return;
    }
    if (bore.size() >= enough) {
      mean /= static_cast<double>(bore.size());
      // The flap's middle: the bore point nearest its centroid (an edge point is a sliver).
      const std::size_t target = *std::min_element(bore.begin(), bore.end(), [&](std::size_t a, std::size_t b) {
        return (c.points[a].cast<double>() - mean).squaredNorm() < (c.points[b].cast<double>() - mean).squaredNorm();
      });
      const Eigen::Vector3d p = c.points[target].cast<double>();
      const Eigen::Vector3d out = radial(p).normalized();
      const double tilt = p_.approach_tilt * M_PI / 180.0;
      const Eigen::Vector3d approach = std::cos(tilt) * out - std::sin(tilt) * n;
      const Eigen::Vector3d along = n.cross(out);  // tangential
      GraspPose g = GraspPose::from_axes(p, approach, p_.jaws == "across_lip" ? along : Eigen::Vector3d(approach.cross(along)));
      g.height_above_floor_m = r.height[target];
      g.score = static_cast<double>(bore.size());
      selectors::draw_choice(ctx, c, g);
      ctx.output("grasp", g);
      return;
    }
    if (p_.otherwise == "nothing")
      return ctx.end_frame("nothing_to_grasp", std::to_string(bore.size()) + " misplaced points lie in the door ring's bore (" +
                                                   std::to_string(p_.min_points) + " needed) and otherwise is nothing");
    // A few points, in the bore and elsewhere: the nearest of them all.
    std::size_t best = c.size();
    for (std::size_t i = 0; i < c.size(); ++i)
      if (r.in_region(i) && c.valid(i) && (best == c.size() || c.points[i].norm() < c.points[best].norm())) best = i;
    if (best == c.size()) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    GraspPose g = selectors::region_pose(c, r.plane, r.height, r.cloth, best, p_.neighbourhood_radius);
    selectors::draw_choice(ctx, c, g);
    ctx.output("grasp", g);
  }

 private:
  Params p_;
};
CREASE_PLUGIN(OverTheLip)
