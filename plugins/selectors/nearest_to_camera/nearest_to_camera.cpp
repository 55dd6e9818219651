// Baseline selector `nearest_to_camera` (recovery): the misplaced cloth point closest to the
// camera, with the region frame of the other baselines (approach = -plane normal, sliding axis
// along the local top). It stands for "grab what sticks out toward you", no wrinkle cues.
#include "common/region_pose.hpp"

using namespace crease;

class NearestToCamera final : public Stage {
 public:
  static PluginInfo info() {
    return {"nearest_to_camera", PluginKind::selector,
            "Baseline: grasp the cloth point nearest the camera (sliding axis from the local principal direction)",
            selectors::region_inputs(), selectors::grasp_outputs(), param_specs<selectors::RegionParams>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<selectors::RegionParams>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "nearest_to_camera");
    const Cloud& c = r.cloud;
    const auto& h = r.height;
    const auto& cloth = r.cloth;
    std::size_t best = c.size();
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i] && std::isfinite(h[i]) && c.valid(i) && (best == c.size() || c.points[i].norm() < c.points[best].norm())) best = i;
    if (best == c.size()) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    GraspPose g = selectors::region_pose(c, ctx.input<Plane>("plane"), h, cloth, best, p_.neighbourhood_radius);
    selectors::draw_choice(ctx, c, g);
    ctx.output("grasp", g);
  }

 private:
  selectors::RegionParams p_;
};
CREASE_PLUGIN(NearestToCamera)
