// Baseline selector `centroid`: the cloth point nearest (in the plane) to the cloth region's
// centroid, as the authors' 2019 code did per cluster.
#include "common/region_pose.hpp"

using namespace crease;

class Centroid final : public Stage {
 public:
  static PluginInfo info() {
    return {"centroid", PluginKind::selector,
            "Baseline: grasp the cloth point nearest to the cloth region's centroid (in the floor plane)",
            selectors::region_inputs(), selectors::grasp_outputs(), param_specs<selectors::RegionParams>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<selectors::RegionParams>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "centroid");
    const auto mean = selectors::region_centroid(r);
    if (!mean) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    const Cloud& c = r.cloud;
    const Plane& pl = r.plane;
    const auto& h = r.height;
    const auto& cloth = r.cloth;
    std::size_t best = c.size();
    double bd = 1e30;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (r.in_region(i)) {
        double d = (pl.project(c.points[i].cast<double>()) - *mean).squaredNorm();
        if (d < bd) bd = d, best = i;
      }
    GraspPose g = selectors::region_pose(c, pl, h, cloth, best, p_.neighbourhood_radius);
    selectors::draw_choice(ctx, c, g);
    ctx.output("grasp", g);
  }

 private:
  selectors::RegionParams p_;
};
CREASE_PLUGIN(Centroid)
