// Cue combiner `entropy_map`: wrinkledness gated by convexity and curvature, weighted by the
// depth map, normalised by its maximum and thresholded (the entropy-map method); also
// projected on the reference plane as a metric 2D image.
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double min_convexity = 0.0;
  double min_curvature = 0.01;
  double wrinkledness_exponent = 1.0;
  double depth_exponent = 1.0;
  double min_peak = 1.0;
  double threshold = 0.65;
  double resolution = 0.005;

  template <class A>
  void describe(A& a) {
    a.real("min_convexity", min_convexity, "", -1.0, 1.0, "gate: convexity must exceed this (convex votes outnumber concave)");
    a.real("min_curvature", min_curvature, "", 0.0, 0.33, "gate: surface variation must reach this (method: 0.01)");
    a.real("wrinkledness_exponent", wrinkledness_exponent, "", 0.0, 4.0, "weight of the wrinkledness term (exponent)");
    a.real("depth_exponent", depth_exponent, "", 0.0, 4.0, "weight of the depth term (exponent; 0 = no depth weighting)");
    a.real("min_peak", min_peak, "", 0.0, 1e6, "nothing to grasp when the unnormalised maximum is below this (method: 1.0)");
    a.real("threshold", threshold, "", 0.0, 1.0,
           "keep points whose normalised value exceeds this (method: 0.65 in a bin, 0.75 in a drum)");
    a.real("resolution", resolution, "m", 0.001, 0.05, "cell size of the projected image");
  }
};
}  // namespace

class EntropyMap final : public Stage {
 public:
  static PluginInfo info() {
    return {"entropy_map",
            PluginKind::cue,
            "Combines the cue maps into the entropy map, projects it on the reference plane and thresholds it",
            {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane, normal up"),
             port<ScalarField>("wrinkledness", "entropy of normal orientations"),
             port<ScalarField>("convexity", "convexity vote in [-1, 1] (optional gate)", true),
             port<ScalarField>("curvature", "surface variation (optional gate)", true),
             port<ScalarField>("depth", "height weight with edges suppressed (optional weight)", true)},
            {port<ScalarField>("entropy", "normalised entropy map in [0, 1]; NaN where not defined"),
             port<PointMask>("segmented", "points whose normalised entropy exceeds the threshold"),
             port<Map2D>("entropy_image", "the normalised entropy map projected on the reference plane (max per cell)")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const Plane& pl = ctx.input<Plane>("plane");
    const auto& w = ctx.input<ScalarField>("wrinkledness").values;
    const ScalarField* conv = ctx.optional_input<ScalarField>("convexity");
    const ScalarField* curv = ctx.optional_input<ScalarField>("curvature");
    const ScalarField* depth = ctx.optional_input<ScalarField>("depth");
    const std::size_t n = c.size();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const double min_conv = p_.min_convexity, min_curv = p_.min_curvature;
    const double we = p_.wrinkledness_exponent, de = p_.depth_exponent;
    ScalarField e;
    e.values.assign(n, nan);
    double peak = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(w[i])) continue;
      double v = std::pow(std::max(0.f, w[i]), we);
      if (conv && !(conv->values[i] > min_conv)) v = 0;
      if (curv && !(curv->values[i] >= min_curv)) v = 0;
      if (depth) v *= std::isfinite(depth->values[i]) ? std::pow(std::max(0.f, depth->values[i]), de) : 0.0;
      e.values[i] = static_cast<float>(v);
      peak = std::max(peak, v);
    }
    PointMask seg;
    seg.values.assign(n, 0);
    const double thr = p_.threshold;
    if (peak > 0)
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(e.values[i])) {
          e.values[i] = static_cast<float>(e.values[i] / peak);
          seg.values[i] = e.values[i] > thr;
        }
    // Projection on the plane: a grid over the bounding box of the defined points.
    Map2D img;
    img.resolution_m = p_.resolution;
    Eigen::Vector3d u, v;
    pl.basis(u, v);
    img.u_axis = u;
    img.v_axis = v;
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(e.values[i])) {
        Eigen::Vector3d q = pl.project(c.points[i].cast<double>());
        umin = std::min(umin, q.dot(u)), umax = std::max(umax, q.dot(u));
        vmin = std::min(vmin, q.dot(v)), vmax = std::max(vmax, q.dot(v));
      }
    if (umax >= umin) {
      img.cols = static_cast<int>((umax - umin) / img.resolution_m) + 1;
      img.rows = static_cast<int>((vmax - vmin) / img.resolution_m) + 1;
      img.origin = pl.project(Eigen::Vector3d::Zero()) + umin * u + vmin * v;
      img.data.assign(static_cast<std::size_t>(img.rows) * img.cols, nan);
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(e.values[i])) {
          Eigen::Vector3d q = pl.project(c.points[i].cast<double>());
          int col = std::min(img.cols - 1, static_cast<int>((q.dot(u) - umin) / img.resolution_m));
          int row = std::min(img.rows - 1, static_cast<int>((q.dot(v) - vmin) / img.resolution_m));
          float& cell = img.at(row, col);
          if (!std::isfinite(cell) || e.values[i] > cell) cell = e.values[i];
        }
    }
    if (ctx.debug()) {
      vis::save_png(ctx.debug_path("entropy.png"), vis::field_image(c, e.values, 0.f, 1.f));
      vis::save_png(ctx.debug_path("segmented.png"), vis::mask_image(c, seg.values, {0, 140, 255}));
      if (img.rows > 0) {
        cv::Mat m(img.rows, img.cols, CV_8U, cv::Scalar(0)), col;
        for (int r = 0; r < img.rows; ++r)
          for (int k = 0; k < img.cols; ++k)
            if (std::isfinite(img.at(r, k))) m.at<uchar>(r, k) = static_cast<uchar>(255 * img.at(r, k));
        cv::applyColorMap(m, col, cv::COLORMAP_TURBO);
        cv::resize(col, col, cv::Size(), 3, 3, cv::INTER_NEAREST);
        vis::save_png(ctx.debug_path("entropy_on_plane.png"), col);
      }
    }
    ctx.output("entropy", std::move(e));
    std::size_t kept = seg.count();
    ctx.output("segmented", std::move(seg));
    ctx.output("entropy_image", std::move(img));
    if (peak < p_.min_peak)
      ctx.end_frame("nothing_to_grasp", "entropy map peak " + std::to_string(peak) + " is below min_peak: no wrinkle worth grasping");
    else if (kept == 0)
      ctx.end_frame("nothing_to_grasp", "no point of the entropy map exceeds the threshold");
  }

 private:
  Params p_;
};
CREASE_PLUGIN(EntropyMap)
