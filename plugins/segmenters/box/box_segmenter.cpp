// Segmenter `box`: keeps the points inside an axis-aligned box of the camera frame and measures
// their height above a given reference plane. For scenes with neither a bin nor a machine model:
// a recording of a cloth hanging from a machine whose model was never captured, a table, a
// fixed work cell whose geometry is known from calibration.
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::vector<double> box_min = {-0.5, -0.5, 0.1};
  std::vector<double> box_max = {0.5, 0.5, 1.5};
  std::vector<double> plane = {0.0, 0.0, -1.0, 1.0};
  double min_height = 0.01;
  long long min_points = 100;

  template <class A>
  void describe(A& a) {
    a.real_list("box_min", box_min, "m", -10.0, 10.0, "box corner x y z (camera frame), lowest values");
    a.real_list("box_max", box_max, "m", -10.0, 10.0, "box corner x y z (camera frame), highest values");
    a.real_list("plane", plane, "", -100.0, 100.0,
                "reference plane nx ny nz d (n.x + d = 0, camera frame), normal toward the camera");
    a.real("min_height", min_height, "m", 0.0, 1.0, "cloth must rise this far above the plane");
    a.integer("min_points", min_points, 1, std::nullopt, "fewer kept points than this = nothing to grasp");
  }
};
}  // namespace

class BoxSegmenter final : public Stage {
 public:
  static PluginInfo info() {
    return {"box",
            PluginKind::segmenter,
            "Keeps the points inside a camera-frame box; the reference plane is given (no bin, no machine model)",
            {port<Cloud>("cloud", "organised scene cloud")},
            {port<PointMask>("inside", "points inside the box and in front of the plane"),
             port<Plane>("plane", "the given reference plane, normal toward the camera"),
             port<ScalarField>("height", "height of every kept point above the plane (m); NaN elsewhere"),
             port<PointMask>("cloth", "kept points at least min_height above the plane")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    const auto lo = params.box_min, hi = params.box_max, pl = params.plane;
    if (lo.size() != 3 || hi.size() != 3) throw Error("box_min and box_max need 3 numbers each (x y z)");
    if (pl.size() != 4) throw Error("plane needs 4 numbers (nx ny nz d)");
    lo_ = Eigen::Vector3d(lo[0], lo[1], lo[2]);
    hi_ = Eigen::Vector3d(hi[0], hi[1], hi[2]);
    if ((hi_ - lo_).minCoeff() <= 0) throw Error("box_max must exceed box_min on every axis");
    const Eigen::Vector3d n(pl[0], pl[1], pl[2]);
    if (n.norm() < 1e-9) throw Error("plane: the normal is zero");
    plane_.normal = n.normalized();
    plane_.offset = pl[3] / n.norm();
    if (plane_.offset < 0) throw Error("plane: its normal must point toward the camera (d > 0 for a plane in front of it)");
    min_h_ = params.min_height;
    min_points_ = static_cast<std::size_t>(params.min_points);
  }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    PointMask inside, cloth;
    inside.values.assign(c.size(), 0);
    cloth.values.assign(c.size(), 0);
    ScalarField height;
    height.unit = "m";
    height.values.assign(c.size(), std::numeric_limits<float>::quiet_NaN());
    std::size_t kept = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d q = c.points[i].cast<double>();
      if ((q - lo_).minCoeff() < 0 || (hi_ - q).minCoeff() < 0) continue;
      const double h = plane_.signed_distance(q);
      if (h < 0) continue;
      inside.values[i] = 1;
      height.values[i] = static_cast<float>(h);
      if (h >= min_h_) cloth.values[i] = 1, ++kept;
    }
    if (ctx.debug()) vis::save_png(ctx.debug_path("segmentation.png"), vis::mask_image(c, inside.values, {60, 200, 60}));
    ctx.output("inside", std::move(inside));
    ctx.output("plane", plane_);
    ctx.output("height", std::move(height));
    ctx.output("cloth", std::move(cloth));
    if (kept < min_points_)
      ctx.end_frame("nothing_to_grasp", std::to_string(kept) + " points in the box rise " + std::to_string(min_h_) + " m above the plane");
  }

 private:
  Eigen::Vector3d lo_, hi_;
  Plane plane_;
  double min_h_ = 0.01;
  std::size_t min_points_ = 100;
};
CREASE_PLUGIN(BoxSegmenter)
