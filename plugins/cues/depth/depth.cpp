// Cue `depth`: the combined depth + edges map. Height above the reference plane (in cm, as the
// method weights entropy by it, favouring the top of the pile), set to 0 on and near depth
// discontinuities (a jump there is an occlusion edge, not a wrinkle).
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double edge_jump = 0.02;
  long long edge_dilation_px = 2;
  double scale = 100.0;

  template <class A>
  void describe(A& a) {
    a.real("edge_jump", edge_jump, "m", 0.002, 0.2, "range jump to a 4-neighbour that marks an edge (method: ~2 cm)");
    a.integer("edge_dilation_px", edge_dilation_px, 0, 10, "edges are widened by this many pixels");
    a.real("scale", scale, "1/m", 0.001, 1e4, "height multiplier (100 = centimetres, the method's unit)");
  }
};
}  // namespace

class DepthEdges final : public Stage {
 public:
  static PluginInfo info() {
    return {"depth",
            PluginKind::cue,
            "Height above the reference plane (cm) with depth-discontinuity edges suppressed",
            {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane, normal up"),
             port<PointMask>("inside", "compute only here (optional)", true)},
            {port<ScalarField>("depth", "height above the plane in cm (0 at edges); NaN outside the mask"),
             port<PointMask>("edges", "depth-discontinuity pixels (dilated)")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const Plane& pl = ctx.input<Plane>("plane");
    const PointMask* mask = ctx.optional_input<PointMask>("inside");
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    const float jump = static_cast<float>(p_.edge_jump);
    cv::Mat edge(H, W, CV_8U, cv::Scalar(0));
    std::vector<float> range(c.size());  // once per pixel, not once per neighbour test
    for (std::size_t i = 0; i < c.size(); ++i) range[i] = c.valid(i) ? c.points[i].norm() : std::numeric_limits<float>::quiet_NaN();
    // A NaN range fails every comparison, so invalid neighbours never make an edge.
    for (int r = 0; r < H; ++r)
      for (int k = 0; k < W; ++k) {
        std::size_t i = static_cast<std::size_t>(r) * W + k;
        const float ri = range[i];
        if (!std::isfinite(ri)) continue;
        bool e = false;
        if (k + 1 < W) e |= std::abs(range[i + 1] - ri) > jump;
        if (k > 0) e |= std::abs(range[i - 1] - ri) > jump;
        if (r + 1 < H) e |= std::abs(range[i + W] - ri) > jump;
        if (r > 0) e |= std::abs(range[i - W] - ri) > jump;
        if (e) edge.at<uchar>(r, k) = 255;
      }
    int d = static_cast<int>(p_.edge_dilation_px);
    if (d > 0) cv::dilate(edge, edge, cv::getStructuringElement(cv::MORPH_RECT, {2 * d + 1, 2 * d + 1}));
    ScalarField f;
    f.unit = "cm";
    f.values.assign(c.size(), std::numeric_limits<float>::quiet_NaN());
    PointMask edges;
    edges.values.assign(c.size(), 0);
    const double scale = p_.scale;
    const std::uint8_t* ed = edge.ptr<std::uint8_t>(0);  // continuous H x W
    for (std::size_t i = 0; i < c.size(); ++i) {
      edges.values[i] = ed[i] != 0;
      if (!c.valid(i) || (mask && !mask->values[i])) continue;
      double h = std::max(0.0, pl.signed_distance(c.points[i].cast<double>()));
      f.values[i] = edges.values[i] ? 0.f : static_cast<float>(h * scale);
    }
    if (ctx.debug()) vis::save_png(ctx.debug_path("depth.png"), vis::field_image(c, f.values));
    ctx.output("depth", std::move(f));
    ctx.output("edges", std::move(edges));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(DepthEdges)
