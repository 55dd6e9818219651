// Baseline selector `highest_point`: the highest cloth point above the floor (a classic
// heuristic for picking clothes from a pile).
#include "common/region_pose.hpp"

using namespace crease;

class HighestPoint final : public Stage {
 public:
  static PluginInfo info() {
    return {"highest_point", PluginKind::selector,
            "Baseline: grasp the highest cloth point above the floor (sliding axis from the local principal direction)",
            selectors::region_inputs(), selectors::grasp_outputs(), param_specs<selectors::RegionParams>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<selectors::RegionParams>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "highest_point");
    const Cloud& c = r.cloud;
    const auto& h = r.height;
    const auto& cloth = r.cloth;
    std::size_t best = c.size();
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i] && std::isfinite(h[i]) && (best == c.size() || h[i] > h[best])) best = i;
    if (best == c.size()) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    GraspPose g = selectors::region_pose(c, ctx.input<Plane>("plane"), h, cloth, best, p_.neighbourhood_radius);
    selectors::draw_choice(ctx, c, g);
    ctx.output("grasp", g);
  }

 private:
  selectors::RegionParams p_;
};
CREASE_PLUGIN(HighestPoint)
