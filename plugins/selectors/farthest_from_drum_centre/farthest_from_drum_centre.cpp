// Selector `farthest_from_drum_centre` (the paper's recovery rule, section III-B): of the
// candidate frames on the misplaced cloth, the one farthest from the drum centre, i.e. the part
// of the cloth that hangs out the most; pushing it toward the centre takes the rest along.
#include "common/region_pose.hpp"

#include <crease/param_struct.hpp>

#include <algorithm>

using namespace crease;

namespace {
struct Params {
  double min_height = 0.0;
  template <class A>
  void describe(A& a) {
    a.real("min_height", min_height, "m", 0.0, 1.0, "candidates closer than this to the machine front are not grasps");
  }
};
}  // namespace

class FarthestFromDrumCentre final : public Stage {
 public:
  static PluginInfo info() {
    return {"farthest_from_drum_centre",
            PluginKind::selector,
            "The paper's recovery rule: the candidate pose farthest from the drum centre",
            {port<Cloud>("cloud", "organised cloud (for the debug picture)"), port<PoseList>("poses", "candidate poses"),
             port<Transform>("drum", "drum frame in the camera (origin = drum centre)")},
            selectors::ranked_grasp_outputs(),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const auto& poses = ctx.input<PoseList>("poses").poses;
    const Eigen::Vector3d centre = ctx.input<Transform>("drum").origin();
    PoseList ranked;
    for (const auto& g : poses) {
      if (g.height_above_floor_m < p_.min_height) continue;
      ranked.poses.push_back(g);
      ranked.poses.back().score = (g.position - centre).norm();
    }
    if (ranked.poses.empty()) return ctx.end_frame("nothing_to_grasp", "no candidate lies at least min_height in front of the machine");
    std::stable_sort(ranked.poses.begin(), ranked.poses.end(), [](const GraspPose& a, const GraspPose& b) { return a.score > b.score; });
    const GraspPose g = ranked.poses.front();
    selectors::draw_choice(ctx, ctx.input<Cloud>("cloud"), g);
    ctx.output("grasp", g);
    ctx.output("ranked", std::move(ranked));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(FarthestFromDrumCentre)
