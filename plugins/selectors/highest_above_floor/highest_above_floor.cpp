// Selector `highest_above_floor` (the paper's bin rule): the candidate farthest above the floor.
#include "common/region_pose.hpp"

using namespace crease;

class HighestAboveFloor final : public Stage {
 public:
  static PluginInfo info() {
    return {"highest_above_floor",
            PluginKind::selector,
            "The paper's bin rule: the candidate pose with the greatest distance from the bin-floor plane",
            {port<Cloud>("cloud", "organised cloud (for the debug picture)"), port<PoseList>("poses", "candidate poses")},
            selectors::grasp_outputs(),
            {param_real("min_height", 0.01, "m", 0.0, 1.0, "candidates lower than this above the floor are not grasps")}};
  }
  void configure(const ParamValues& p) override { p_ = p; }
  void process(StageContext& ctx) override {
    const auto& poses = ctx.input<PoseList>("poses").poses;
    const GraspPose* best = nullptr;
    for (const auto& g : poses)
      if (g.height_above_floor_m >= p_.real("min_height") && (!best || g.height_above_floor_m > best->height_above_floor_m)) best = &g;
    if (!best) return ctx.end_frame("nothing_to_grasp", "no candidate lies at least min_height above the floor");
    GraspPose g = *best;
    g.score = g.height_above_floor_m;
    selectors::draw_choice(ctx, ctx.input<Cloud>("cloud"), g);
    ctx.output("grasp", g);
  }

 private:
  ParamValues p_;
};
CREASE_PLUGIN(HighestAboveFloor)
