// Cue `curvature`: surface variation l0 / (l0 + l1 + l2) of a local window (integral images).
#include <crease/perception/debug_image.hpp>
#include <crease/perception/organized.hpp>
#include <crease/perception/surface.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double radius = 0.03;
  double max_depth_change = 0.02;
  long long lattice = 0;

  template <class A>
  void describe(A& a) {
    a.real("radius", radius, "m", 0.002, 0.1,
           "half-size of the covariance window at the median depth (the method's MLS radius, 3 cm)");
    a.real("max_depth_change", max_depth_change, "", 0.001, 0.2, "relative depth change that breaks a neighbourhood");
    a.integer("lattice", lattice, 0, 16,
              "windows evaluated every N pixels of both axes, filled in between; 0 = as densely as the PicoFlexx samples the "
              "view (1 at 224x171, 3 at 640x480). Shared moments bring their own");
  }
};
}  // namespace

class Curvature final : public Stage {
 public:
  static PluginInfo info() {
    return {"curvature",
            PluginKind::cue,
            "Surface variation (curvature) per point from the covariance of a metric window",
            {port<Cloud>("cloud", "organised cloud"), port<PointMask>("inside", "compute only here (optional)", true),
             port<SurfaceMoments>("moments", "moment images of the cloud (the normals stage's); computed here when unconnected", true)},
            {port<ScalarField>("curvature", "surface variation in [0, 1/3]; NaN outside the mask")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const PointMask* mask = ctx.optional_input<PointMask>("inside");
    if (!c.organized()) throw InputError("curvature needs an organised cloud");
    const double depth = organized::median_depth(c, mask ? mask->values : std::vector<std::uint8_t>{}), focal = organized::focal_px(c);
    int r = organized::pixel_radius(p_.radius, depth, focal);
    const int lattice = p_.lattice > 0 ? static_cast<int>(p_.lattice) : organized::resolution_lattice(focal);
    const float factor = static_cast<float>(p_.max_depth_change);
    const SurfaceMoments* shared = ctx.optional_input<SurfaceMoments>("moments");
    SurfaceMoments own;
    if (!shared) {
      surface::compute_moments(c, factor, own, lattice);
    } else if (shared->depth_change_factor != factor) {  // same sums, other depth edges
      own = *shared;
      surface::compute_edge_distance(c, factor, own);
    }
    const SurfaceMoments& m = shared && shared->depth_change_factor == factor ? *shared : own;
    ScalarField f{{}, ""};
    surface::estimate(c, m, 2 * r + 1, nullptr, &f.values, mask ? &mask->values : nullptr);
    if (ctx.debug()) vis::save_png(ctx.debug_path("curvature.png"), vis::field_image(c, f.values, 0.f, 0.05f));
    ctx.output("curvature", std::move(f));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(Curvature)
