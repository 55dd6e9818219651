// Selector `highest_above_floor` (the paper's bin rule): the candidate farthest above the floor.
#include "common/region_pose.hpp"

#include <crease/geometry.hpp>
#include <crease/param_struct.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace crease;

namespace {
struct Params {
  double min_height = 0.01, jaw_reach = 0.045, wall_clearance = 0.03, min_crest_curvature = 0.0, avoid_within = 0.03, fold_within = 0.0;
  double min_tip_drop = 0.0, tip_drop_within = 0.02, finger_thickness = 0.01, pad_width = 0.02;
  bool avoid_walls = true;
  std::vector<double> avoid_points;
  template <class A>
  void describe(A& a) {
    a.real("min_height", min_height, "m", 0.0, 1.0, "candidates lower than this above the floor are not grasps");
    a.boolean("avoid_walls", avoid_walls,
              "beyond the paper: skip candidates whose open jaws would land on or outside the rim (finger collision with the bin "
              "wall); when every candidate would, the paper's choice stands");
    a.real("jaw_reach", jaw_reach, "m", 0.0, 0.3, "half the open jaws' outer width along the closing axis (70 mm gap + 10 mm fingers)");
    a.real("wall_clearance", wall_clearance, "m", 0.0, 0.2,
           "the open jaws keep this far inside the rim contour (its outer edge: a 2 cm wall top plus 1 cm)");
    a.real("min_crest_curvature", min_crest_curvature, "1/m", 0.0, 1000.0,
           "beyond the paper: candidates whose cloth curves down across the jaws by less than this (the pose's "
           "crest_curvature; unmeasured counts as flat) rank after those that curve more, each group by height: the pads "
           "pinch a flat or sloping patch edge-on and it slips (docs/09, \"Flat targets\"). 0: off, the paper's rule");
    a.real_list("avoid_points", avoid_points, "m", -100.0, 100.0,
                "beyond the paper: spots where grasps failed, x y z triples in the world frame (a task sets them: where two "
                "picks of the episode slipped); candidates whose target lies within avoid_within of one rank after the others "
                "clear of the walls, each group by height. Empty: none");
    a.real("avoid_within", avoid_within, "m", 0.0, 0.2, "how near an avoid_points spot a target counts as that spot");
    a.real("fold_within", fold_within, "m", 0.0, 0.05,
           "beyond the paper: of the first-ranked candidates (clear of the walls and of spots to avoid), those within this "
           "of the highest one's height go first in the order of their fold's drop across the open jaws, deepest first "
           "(fold_drop_m: the lesser, over the jaws' two sides, of how far the cloud falls below the target at its lowest "
           "1.5-3.5 cm out along the closing axis). The highest point of a low dome gives the pads no walls to pinch, and "
           "slips; a fold a little lower that drops away on both sides gives them two (docs/09, \"A fold between the "
           "pads\"). 0: off, the paper's rule");
    a.real("min_tip_drop", min_tip_drop, "m", 0.0, 0.1,
           "beyond the paper: of the first-ranked candidates, those within tip_drop_within of the highest one's height whose "
           "two open fingers can each go this far below the target before they touch the cloth seen under their pads "
           "(tip_drop_m) go first, by height: fingers that land on the pile stop at the press force above the planned depth, "
           "and the pads close over the crest's top alone (docs/09, \"Where the fingers land\"). 0: off, the paper's rule");
    a.real("tip_drop_within", tip_drop_within, "m", 0.0, 0.1,
           "min_tip_drop: how much lower than the highest candidate a candidate whose fingers drop freely may lie");
    a.real("finger_thickness", finger_thickness, "m", 0.001, 0.05,
           "min_tip_drop: each finger's thickness along the closing axis (its pad's outer edge at jaw_reach)");
    a.real("pad_width", pad_width, "m", 0.001, 0.1, "min_tip_drop: each finger pad's width along the sliding axis");
  }
};

// How far the cloth drops away on both sides of a target across the open jaws: per side, the
// lowest cloud point (along the approach, below the target) 1.5-3.5 cm out along the closing
// axis within 6 mm of the jaws' line; the lesser of the two sides. NaN when a side has no point.
// (A brute-force scan: a few dozen candidates over one view, no search structure needed.)
double fold_drop_m(const Cloud& cloud, const GraspPose& g) {
  constexpr double inner = 0.015, outer = 0.035, half_width = 0.006;
  const Eigen::Vector3d c = g.closing_axis(), s = g.sliding_axis(), a = g.approach_axis();
  double lowest[2] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  bool seen[2] = {false, false};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3d q = cloud.points[i].cast<double>() - g.position;
    const double across = q.dot(c);
    if (std::abs(q.dot(s)) > half_width || std::abs(across) < inner || std::abs(across) > outer) continue;
    const int side = across > 0 ? 0 : 1;
    lowest[side] = std::max(lowest[side], q.dot(a));  // depth below the target along the approach
    seen[side] = true;
  }
  if (!seen[0] || !seen[1]) return std::numeric_limits<double>::quiet_NaN();
  return std::min(lowest[0], lowest[1]);
}
}  // namespace

class HighestAboveFloor final : public Stage {
 public:
  static PluginInfo info() {
    return {"highest_above_floor",
            PluginKind::selector,
            "The paper's bin rule: the candidate pose with the greatest distance from the bin-floor plane",
            {port<Cloud>("cloud", "organised cloud (for the debug picture)"), port<PoseList>("poses", "candidate poses"),
             port<Plane>("plane", "bin-floor plane (for the wall check)", true),
             port<Polygon>("contour", "the bin's rim (for the wall check)", true)},
            selectors::ranked_grasp_outputs(),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override {
    p_ = read_params<Params>(p);
    if (p_.avoid_points.size() % 3 != 0)
      throw Error("highest_above_floor: avoid_points holds " + std::to_string(p_.avoid_points.size()) +
                        " numbers, not x y z triples");
  }
  void process(StageContext& ctx) override {
    const auto& poses = ctx.input<PoseList>("poses").poses;
    const Plane* plane = ctx.optional_input<Plane>("plane");
    const Polygon* rim = ctx.optional_input<Polygon>("contour");
    const bool check = p_.avoid_walls && plane && rim && rim->vertices.size() >= 3;
    auto clear_of_walls = [&](const GraspPose& g) {
      if (!check) return true;
      Eigen::Vector3d u, v;
      plane->basis(u, v);
      std::vector<Eigen::Vector2d> poly;
      for (const auto& x : rim->vertices) poly.emplace_back(x.dot(u), x.dot(v));
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector3d tip = plane->project(g.position + side * p_.jaw_reach * g.closing_axis());
        const Eigen::Vector2d q(tip.dot(u), tip.dot(v));
        bool inside = false;
        double edge = 1e9;
        for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
          const Eigen::Vector2d &a = poly[i], &b = poly[j];
          if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
          const double t = std::clamp((q - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
          edge = std::min(edge, (q - (a + t * (b - a))).norm());
        }
        if (!inside || edge < p_.wall_clearance) return false;
      }
      return true;
    };
    // Ranked: the candidates clear of the walls (crests first, then flatter ones, then those at a
    // spot to avoid) by height, then (the paper's rule alone) the others.
    auto crest = [&](const GraspPose& g) { return p_.min_crest_curvature <= 0 || g.crest_curvature_per_m >= p_.min_crest_curvature; };
    // The spots to avoid are in the world, the candidates in the camera frame: the frame must say
    // where its camera was.
    std::vector<Eigen::Vector3d> avoid_C;
    if (!p_.avoid_points.empty()) {
      const Cloud& cloud = ctx.input<Cloud>("cloud");
      if (!cloud.X_WS)
        throw StageError("highest_above_floor: avoid_points are in the world frame, but frame '" + ctx.frame().name +
                         "' does not say where its camera was (no sensor pose)");
      for (std::size_t k = 0; k + 2 < p_.avoid_points.size(); k += 3)
        avoid_C.push_back(cloud.X_WS->inverse() * Eigen::Vector3d(p_.avoid_points[k], p_.avoid_points[k + 1], p_.avoid_points[k + 2]));
    }
    auto avoided = [&](const GraspPose& g) {
      for (const auto& a : avoid_C)
        if ((g.position - a).norm() < p_.avoid_within) return true;
      return false;
    };
    PoseList ranked;
    std::vector<GraspPose> flat, at_failed_spots, against_walls;
    for (const auto& g : poses) {
      if (g.height_above_floor_m < p_.min_height) continue;
      const bool clear = clear_of_walls(g), failed_spot = clear && avoided(g);
      (!clear ? against_walls : failed_spot ? at_failed_spots : crest(g) ? ranked.poses : flat).push_back(g);
    }
    auto higher = [](const GraspPose& a, const GraspPose& b) { return a.height_above_floor_m > b.height_above_floor_m; };
    std::stable_sort(ranked.poses.begin(), ranked.poses.end(), higher);
    if (p_.fold_within > 0 && !ranked.poses.empty()) {
      // The near-highest candidates, deepest fold first (unmeasured last); the rest keep height order.
      const Cloud& cloud = ctx.input<Cloud>("cloud");
      const double top = ranked.poses.front().height_above_floor_m;
      const auto near_top_end = std::find_if(ranked.poses.begin(), ranked.poses.end(),
                                             [&](const GraspPose& g) { return g.height_above_floor_m < top - p_.fold_within; });
      std::vector<std::pair<double, GraspPose>> near;
      for (auto it = ranked.poses.begin(); it != near_top_end; ++it) {
        const double d = fold_drop_m(cloud, *it);
        near.emplace_back(std::isfinite(d) ? d : -std::numeric_limits<double>::infinity(), *it);
      }
      std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      for (std::size_t k = 0; k < near.size(); ++k) ranked.poses[k] = near[k].second;
    }
    if (p_.min_tip_drop > 0 && !ranked.poses.empty()) {
      // The near-highest candidates whose fingers drop freely first, by height; the rest keep theirs.
      const Cloud& cloud = ctx.input<Cloud>("cloud");
      const double top = ranked.poses.front().height_above_floor_m;
      std::vector<GraspPose> free, rest;
      for (const auto& g : ranked.poses) {
        const double d = g.height_above_floor_m >= top - p_.tip_drop_within
                             ? fingertip_drop_m(cloud, g, p_.jaw_reach, p_.finger_thickness, p_.pad_width)
                             : std::numeric_limits<double>::quiet_NaN();
        (d >= p_.min_tip_drop ? free : rest).push_back(g);
      }
      ranked.poses = std::move(free);
      ranked.poses.insert(ranked.poses.end(), rest.begin(), rest.end());
    }
    std::stable_sort(flat.begin(), flat.end(), higher);
    std::stable_sort(at_failed_spots.begin(), at_failed_spots.end(), higher);
    std::stable_sort(against_walls.begin(), against_walls.end(), higher);
    ranked.poses.insert(ranked.poses.end(), flat.begin(), flat.end());
    ranked.poses.insert(ranked.poses.end(), at_failed_spots.begin(), at_failed_spots.end());
    ranked.poses.insert(ranked.poses.end(), against_walls.begin(), against_walls.end());
    if (ranked.poses.empty()) return ctx.end_frame("nothing_to_grasp", "no candidate lies at least min_height above the floor");
    for (auto& r : ranked.poses) r.score = r.height_above_floor_m;
    const GraspPose g = ranked.poses.front();
    selectors::draw_choice(ctx, ctx.input<Cloud>("cloud"), g);
    ctx.output("grasp", g);
    ctx.output("ranked", std::move(ranked));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(HighestAboveFloor)
