// Cue `normals`: per-pixel surface normals from integral images of the organised cloud.
#include <crease/perception/debug_image.hpp>
#include <crease/perception/organized.hpp>
#include <crease/perception/surface.hpp>
#include <crease/plugin.hpp>

using namespace crease;

class Normals final : public Stage {
 public:
  static PluginInfo info() {
    return {"normals",
            PluginKind::cue,
            "Surface normals (facing the camera) by integral-image covariance over a metric window",
            {port<Cloud>("cloud", "organised cloud")},
            {port<NormalField>("normals", "unit normal per point, NaN where undefined")},
            {param_real("radius", 0.015, "m", 0.002, 0.1, "half-size of the smoothing window at the scene's median depth"),
             param_real("max_depth_change", 0.02, "", 0.001, 0.2, "relative depth change that breaks a neighbourhood (depth edges)")}};
  }
  void configure(const ParamValues& p) override { p_ = p; }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    if (!c.organized()) throw InputError("normals needs an organised cloud");
    int r = organized::pixel_radius(p_.real("radius"), organized::median_depth(c), organized::focal_px(c));
    auto e = surface::integral_image(c, 2 * r + 1, static_cast<float>(p_.real("max_depth_change")));
    if (ctx.debug()) {
      std::vector<float> tilt(c.size());
      for (std::size_t i = 0; i < c.size(); ++i) tilt[i] = std::acos(std::clamp(-e.normals[i].z(), -1.f, 1.f));
      vis::save_png(ctx.debug_path("normal_tilt.png"), vis::field_image(c, tilt, 0.f, 1.2f));
    }
    ctx.output("normals", NormalField{std::move(e.normals)});
  }

 private:
  ParamValues p_;
};
CREASE_PLUGIN(Normals)
