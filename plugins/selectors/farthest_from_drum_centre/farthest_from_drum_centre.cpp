// Selector `farthest_from_drum_centre` (the paper's recovery rule, section III-B): of the
// candidate frames on the misplaced cloth, the one farthest from the drum centre, i.e. the part
// of the cloth that hangs out the most; pushing it toward the centre takes the rest along.
#include "common/region_pose.hpp"

using namespace crease;

class FarthestFromDrumCentre final : public Stage {
 public:
  static PluginInfo info() {
    return {"farthest_from_drum_centre",
            PluginKind::selector,
            "The paper's recovery rule: the candidate pose farthest from the drum centre",
            {port<Cloud>("cloud", "organised cloud (for the debug picture)"), port<PoseList>("poses", "candidate poses"),
             port<Transform>("drum", "drum frame in the camera (origin = drum centre)")},
            selectors::grasp_outputs(),
            {param_real("min_height", 0.0, "m", 0.0, 1.0, "candidates closer than this to the machine front are not grasps")}};
  }
  void configure(const ParamValues& p) override { p_ = p; }
  void process(StageContext& ctx) override {
    const auto& poses = ctx.input<PoseList>("poses").poses;
    const Eigen::Vector3d centre = ctx.input<Transform>("drum").origin();
    const GraspPose* best = nullptr;
    double best_d = -1;
    for (const auto& g : poses) {
      if (g.height_above_floor_m < p_.real("min_height")) continue;
      const double d = (g.position - centre).norm();
      if (d > best_d) best_d = d, best = &g;
    }
    if (!best) return ctx.end_frame("nothing_to_grasp", "no candidate lies at least min_height in front of the machine");
    GraspPose g = *best;
    g.score = best_d;
    selectors::draw_choice(ctx, ctx.input<Cloud>("cloud"), g);
    ctx.output("grasp", g);
  }

 private:
  ParamValues p_;
};
CREASE_PLUGIN(FarthestFromDrumCentre)
