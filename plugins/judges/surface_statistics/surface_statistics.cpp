// Judge `surface_statistics`: how a cloth surface looks, measured the same way on real
// recordings and on simulated scenes, so the simulated piles can be checked against the real
// ones (docs/simulation.md, "Realism"): the distribution of surface tilt (angle between the
// normal and the floor normal) and of local relief (height above the mean height of a window
// around the point) over cloth points.
#include <crease/perception/organized.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <algorithm>
#include <cmath>

using namespace crease;

namespace {
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}
}  // namespace

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double relief_radius = 0.02;
  long long min_points = 200;

  template <class A>
  void describe(A& a) {
    a.real("relief_radius", relief_radius, "m", 0.005, 0.1, "half-size of the window whose mean height relief is measured from");
    a.integer("min_points", min_points, 1, 1e6, "fewer cloth points: the frame has no statistics (reported as 0 points)");
  }
};
}  // namespace

class SurfaceStatistics final : public Stage {
 public:
  static PluginInfo info() {
    return {"surface_statistics",
            PluginKind::judge,
            "Cloth surface statistics for sim-vs-real comparison: percentiles of surface tilt and of local relief over cloth points",
            {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane (bin floor), normal up"),
             port<NormalField>("normals", "surface normals"), port<ScalarField>("height", "height above the floor (m)"),
             port<PointMask>("cloth", "cloth points")},
            {port<Report>("surface", "tilt_p25/p50/p75/p90 (deg), relief_p50/p75/p90 (m), height_p50/p90 (m), cloth_points")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const Plane& pl = ctx.input<Plane>("plane");
    const auto& n = ctx.input<NormalField>("normals").normals;
    const auto& h = ctx.input<ScalarField>("height").values;
    const auto& cloth = ctx.input<PointMask>("cloth").values;
    if (!c.organized()) throw InputError("surface_statistics needs an organised cloud");
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    const int r = organized::pixel_radius(p_.relief_radius, organized::median_depth(c, cloth), organized::focal_px(c));
    // Mean height over the window by a summed-area table of the cloth heights (NaN-free cells).
    std::vector<double> sum(static_cast<std::size_t>((W + 1) * (H + 1)), 0.0), cnt(sum.size(), 0.0);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y * W + x);
        const bool ok = cloth[i] && std::isfinite(h[i]);
        const std::size_t k = static_cast<std::size_t>((y + 1) * (W + 1) + x + 1);
        sum[k] = (ok ? h[i] : 0.0) + sum[k - 1] + sum[k - static_cast<std::size_t>(W + 1)] - sum[k - static_cast<std::size_t>(W + 2)];
        cnt[k] = (ok ? 1.0 : 0.0) + cnt[k - 1] + cnt[k - static_cast<std::size_t>(W + 1)] - cnt[k - static_cast<std::size_t>(W + 2)];
      }
    auto box = [&](const std::vector<double>& t, int x0, int y0, int x1, int y1) {
      auto at = [&](int x, int y) { return t[static_cast<std::size_t>(y * (W + 1) + x)]; };
      return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
    };
    std::vector<double> tilt, relief, height;
    const Eigen::Vector3f up = pl.normal.cast<float>();
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y * W + x);
        if (!cloth[i] || !std::isfinite(h[i]) || !n[i].allFinite()) continue;
        tilt.push_back(std::acos(std::min(1.0f, std::abs(n[i].dot(up)))) * 180.0 / M_PI);
        const int x0 = std::max(0, x - r), y0 = std::max(0, y - r), x1 = std::min(W, x + r + 1), y1 = std::min(H, y + r + 1);
        const double k = box(cnt, x0, y0, x1, y1);
        if (k > 0) relief.push_back(std::abs(h[i] - box(sum, x0, y0, x1, y1) / k));
        height.push_back(h[i]);
      }
    Report rep;
    rep.set("cloth_points", static_cast<double>(tilt.size()));
    if (static_cast<long long>(tilt.size()) >= p_.min_points) {
      for (double q : {0.25, 0.5, 0.75, 0.9}) rep.set("tilt_p" + std::to_string(static_cast<int>(q * 100)) + "_deg", percentile(tilt, q));
      for (double q : {0.5, 0.75, 0.9}) rep.set("relief_p" + std::to_string(static_cast<int>(q * 100)) + "_m", percentile(relief, q));
      for (double q : {0.5, 0.9}) rep.set("height_p" + std::to_string(static_cast<int>(q * 100)) + "_m", percentile(height, q));
    }
    ctx.output("surface", std::move(rep));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(SurfaceStatistics)
