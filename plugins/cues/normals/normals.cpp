// Cue `normals`: per-pixel surface normals from integral images of the organised cloud.
#include <crease/perception/debug_image.hpp>
#include <crease/perception/organized.hpp>
#include <crease/perception/surface.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double radius = 0.015;
  double max_depth_change = 0.02;
  long long lattice = 0;

  template <class A>
  void describe(A& a) {
    a.real("radius", radius, "m", 0.002, 0.1, "half-size of the smoothing window at the scene's median depth");
    a.real("max_depth_change", max_depth_change, "", 0.001, 0.2,
           "relative depth change that breaks a neighbourhood (depth edges)");
    a.integer("lattice", lattice, 0, 16,
              "windows evaluated every N pixels of both axes, filled in between; 0 = as densely as the PicoFlexx samples the "
              "view (1 at 224x171, 3 at 640x480)");
  }
};
}  // namespace

class Normals final : public Stage {
 public:
  static PluginInfo info() {
    return {"normals",
            PluginKind::cue,
            "Surface normals (facing the camera) by integral-image covariance over a metric window; also the moment images other cues can share",
            {port<Cloud>("cloud", "organised cloud"),
             port<PointMask>("inside", "compute only here and within `radius` of it, where neighbour cues (convexity) look (optional)", true)},
            {port<NormalField>("normals", "unit normal per point, NaN where undefined"),
             port<SurfaceMoments>("moments", "integral images of the point moments, for cues with other windows (curvature)")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    if (!c.organized()) throw InputError("normals needs an organised cloud");
    const double depth = organized::median_depth(c), focal = organized::focal_px(c);
    int r = organized::pixel_radius(p_.radius, depth, focal);
    const int lattice = p_.lattice > 0 ? static_cast<int>(p_.lattice) : organized::resolution_lattice(focal);
    SurfaceMoments m;
    surface::compute_moments(c, static_cast<float>(p_.max_depth_change), m, lattice);
    NormalField f;
    std::vector<std::uint8_t> near_mask;
    if (const PointMask* mask = ctx.optional_input<PointMask>("inside")) {
      if (mask->values.size() != c.size()) throw StageError("the inside mask and the cloud sizes differ");
      cv::Mat in(static_cast<int>(c.height), static_cast<int>(c.width), CV_8U, const_cast<std::uint8_t*>(mask->values.data()));
      cv::Mat out;
      cv::dilate(in, out, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}));
      near_mask.assign(out.data, out.data + c.size());
    }
    surface::estimate(c, m, 2 * r + 1, &f.normals, nullptr, near_mask.empty() ? nullptr : &near_mask);
    if (ctx.debug()) {
      std::vector<float> tilt(c.size());
      for (std::size_t i = 0; i < c.size(); ++i) tilt[i] = std::acos(std::clamp(-f.normals[i].z(), -1.f, 1.f));
      vis::save_png(ctx.debug_path("normal_tilt.png"), vis::field_image(c, tilt, 0.f, 1.2f));
    }
    ctx.output("normals", std::move(f));
    ctx.output("moments", std::move(m));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(Normals)
