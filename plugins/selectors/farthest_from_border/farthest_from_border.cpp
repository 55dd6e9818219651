// Baseline selector `farthest_from_border`: the interior cloth point farthest from the cloth
// region's border (distance transform of the region rasterised in the floor plane).
#include "common/region_pose.hpp"

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
struct Params : selectors::RegionParams {
  double resolution = 0.005;
  template <class A>
  void describe(A& a) {
    RegionParams::describe(a);
    a.real("resolution", resolution, "m", 0.001, 0.05, "cell size of the rasterised cloth region");
  }
};
}  // namespace

class FarthestFromBorder final : public Stage {
 public:
  static PluginInfo info() {
    return {"farthest_from_border", PluginKind::selector,
            "Baseline: grasp the interior cloth point farthest from the cloth region's border",
            selectors::region_inputs(), selectors::grasp_outputs(),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const auto r = selectors::region_view(ctx, "farthest_from_border");
    const Cloud& c = r.cloud;
    const Plane& pl = r.plane;
    const auto& h = r.height;
    const auto& cloth = r.cloth;
    Eigen::Vector3d u, v;
    pl.basis(u, v);
    double umin = 1e9, vmin = 1e9, umax = -1e9, vmax = -1e9;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i]) {
        Eigen::Vector3d q = c.points[i].cast<double>();
        umin = std::min(umin, q.dot(u)), umax = std::max(umax, q.dot(u));
        vmin = std::min(vmin, q.dot(v)), vmax = std::max(vmax, q.dot(v));
      }
    if (umax < umin) return ctx.end_frame("nothing_to_grasp", "no cloth region");
    const double res = p_.resolution;
    const int pad = 2;
    cv::Mat m(static_cast<int>((vmax - vmin) / res) + 1 + 2 * pad, static_cast<int>((umax - umin) / res) + 1 + 2 * pad, CV_8U, cv::Scalar(0));
    auto cell = [&](std::size_t i) {
      Eigen::Vector3d q = c.points[i].cast<double>();
      return cv::Point(static_cast<int>((q.dot(u) - umin) / res) + pad, static_cast<int>((q.dot(v) - vmin) / res) + pad);
    };
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i]) m.at<uchar>(cell(i)) = 255;
    cv::morphologyEx(m, m, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
    cv::Mat dist;
    cv::distanceTransform(m, dist, cv::DIST_L2, 5);
    std::size_t best = c.size();
    float bd = -1;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i] && std::isfinite(h[i])) {
        float d = dist.at<float>(cell(i));
        if (d > bd) bd = d, best = i;
      }
    GraspPose g = selectors::region_pose(c, pl, h, cloth, best, p_.neighbourhood_radius);
    g.score = bd * res;
    selectors::draw_choice(ctx, c, g);
    ctx.output("grasp", g);
  }

 private:
  Params p_;
};
CREASE_PLUGIN(FarthestFromBorder)
