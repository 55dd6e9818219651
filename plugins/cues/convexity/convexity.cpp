// Cue `convexity`: ridge (+) versus valley (-) from neighbouring normals. Each of the 8 image
// neighbours at `neighbour_distance` whose normal differs by more than `min_angle` votes by the
// local convexity criterion (n_i - n_j) . (p_i - p_j) > 0 => convex (the normals open away
// from each other). Output (convex - concave) / voters in [-1, 1]; 0 where nobody votes (flat).
#include <crease/perception/debug_image.hpp>
#include <crease/perception/organized.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double neighbour_distance = 0.005;
  double min_angle = 5.0 * M_PI / 180.0;

  template <class A>
  void describe(A& a) {
    a.real("neighbour_distance", neighbour_distance, "m", 0.001, 0.05,
           "distance to the 8 neighbours at the median depth (method: 8 nearest on a 5 mm grid)");
    a.real("min_angle", min_angle, "rad", 0.0, 1.5, "neighbours whose normals differ less do not vote (method: 5 deg)");
  }
};
}  // namespace

class Convexity final : public Stage {
 public:
  static PluginInfo info() {
    return {"convexity",
            PluginKind::cue,
            "Local convexity vote of the 8 neighbours' normals: +1 ridge, -1 valley, 0 flat",
            {port<Cloud>("cloud", "organised cloud"), port<NormalField>("normals", "normals facing the camera"),
             port<PointMask>("inside", "compute only here (optional)", true)},
            {port<ScalarField>("convexity", "(convex - concave votes) / voters, in [-1, 1]; NaN outside the mask")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const auto& nf = ctx.input<NormalField>("normals").normals;
    const PointMask* mask = ctx.optional_input<PointMask>("inside");
    if (nf.size() != c.size()) throw StageError("normals and cloud sizes differ");
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    const int s = organized::pixel_radius(p_.neighbour_distance,
                                          organized::median_depth(c, mask ? mask->values : std::vector<std::uint8_t>{}), organized::focal_px(c));
    const float cos_min = static_cast<float>(std::cos(p_.min_angle));
    ScalarField f;
    f.values.assign(c.size(), std::numeric_limits<float>::quiet_NaN());
    const int dr[8] = {-1, -1, -1, 0, 0, 1, 1, 1}, dc[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
    for (int r = 0; r < H; ++r)
      for (int k = 0; k < W; ++k) {
        std::size_t i = static_cast<std::size_t>(r) * W + k;
        if ((mask && !mask->values[i]) || !std::isfinite(nf[i].x())) continue;
        int convex = 0, concave = 0;
        for (int q = 0; q < 8; ++q) {
          int rr = r + s * dr[q], kk = k + s * dc[q];
          if (rr < 0 || rr >= H || kk < 0 || kk >= W) continue;
          std::size_t j = static_cast<std::size_t>(rr) * W + kk;
          if (!std::isfinite(nf[j].x()) || nf[i].dot(nf[j]) > cos_min) continue;
          ((nf[i] - nf[j]).dot(c.points[i] - c.points[j]) > 0 ? convex : concave)++;
        }
        f.values[i] = convex + concave ? static_cast<float>(convex - concave) / (convex + concave) : 0.f;
      }
    if (ctx.debug()) vis::save_png(ctx.debug_path("convexity.png"), vis::field_image(c, f.values, -1.f, 1.f));
    ctx.output("convexity", std::move(f));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(Convexity)
