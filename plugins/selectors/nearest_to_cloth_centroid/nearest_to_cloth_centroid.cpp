// Selector `nearest_to_cloth_centroid` (beyond the paper, for recovery): of the candidate wrinkle
// frames, the one nearest (in the reference plane) to the centroid of the cloth region.
//
// Why: the paper's recovery rule takes the candidate farthest from the drum centre, which on a
// cloth hanging out of the door is its lowest tip. Pushed from the tip, a hanging strip folds
// under the jaws and the fingers meet the ring or the floor (docs/06, suite (a): 0.26 judged),
// while the region baseline that aims at the middle of the hanging part got 0.62. This keeps the
// paper's frames (their sliding axis follows the wrinkle, which on a hanging strip runs down it,
// so the jaws close across it) and takes their position from the middle of the misplaced cloth.
// Candidates farther than `max_distance` from the centroid are not ranked; with none left the
// frame ends `nothing_to_grasp`, so a `fallback_for` stage (the `centroid` baseline) can grasp.
#include "common/region_pose.hpp"

#include <crease/param_struct.hpp>

#include <algorithm>

using namespace crease;

namespace {
struct Params {
  double max_distance = 0.08, min_height = 0.0;
  template <class A>
  void describe(A& a) {
    a.real("max_distance", max_distance, "m", 0.005, 1.0,
           "candidates farther than this from the cloth centroid (in the reference plane) are not ranked");
    a.real("min_height", min_height, "m", 0.0, 1.0, "candidates closer than this to the reference plane are not grasps");
  }
};
}  // namespace

class NearestToClothCentroid final : public Stage {
 public:
  static PluginInfo info() {
    return {"nearest_to_cloth_centroid",
            PluginKind::selector,
            "Beyond the paper: the candidate pose nearest the cloth region's centroid (in the reference plane)",
            {port<Cloud>("cloud", "organised cloud"), port<PoseList>("poses", "candidate poses"),
             port<Plane>("plane", "reference plane (the machine front in recovery, the floor in a bin)"),
             port<ScalarField>("height", "height of the kept points above the reference plane"),
             port<PointMask>("cloth", "the cloth region (recovery: the misplaced points)")},
            selectors::ranked_grasp_outputs(),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "nearest_to_cloth_centroid");
    const auto centroid = selectors::region_centroid(r);
    if (!centroid) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    PoseList ranked;
    for (const auto& g : ctx.input<PoseList>("poses").poses) {
      if (g.height_above_floor_m < p_.min_height) continue;
      const double d = (r.plane.project(g.position) - *centroid).norm();
      if (d > p_.max_distance) continue;
      ranked.poses.push_back(g);
      ranked.poses.back().score = -d;  // nearer is better; the ranking is by this score, descending
    }
    if (ranked.poses.empty())
      return ctx.end_frame("nothing_to_grasp", "no candidate lies within max_distance of the cloth centroid");
    std::stable_sort(ranked.poses.begin(), ranked.poses.end(), [](const GraspPose& a, const GraspPose& b) { return a.score > b.score; });
    const GraspPose g = ranked.poses.front();
    selectors::draw_choice(ctx, r.cloud, g);
    ctx.output("grasp", g);
    ctx.output("ranked", std::move(ranked));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(NearestToClothCentroid)
