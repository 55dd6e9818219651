// Pose estimator `spline_frames` (the paper, section III-B): splines projected on the reference
// plane; per control (path) node, the target is the closest spline point; the frame has
// sliding axis = spline tangent projected on the plane, approach axis = -plane normal (into the
// bin), closing = sliding x approach.
#include "wrinkle_path.hpp"

#include <crease/perception/debug_image.hpp>
#include <crease/perception/ply.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double top_radius = 0.02;
  std::string tangent = "secant";
  long long secant_span = 2;
  long long samples = 400;
  double frame_length = 0.05;
  std::string sliding = "spline";
  double ridge_radius = 0.025, ridge_min_curvature = 15.0;

  template <class A>
  void describe(A& a) {
    a.real("top_radius", top_radius, "m", 0.001, 0.2,
           "radius (in the plane) of the neighbourhood whose highest point is the local cloth top");
    a.text("tangent", tangent, {"secant", "derivative"},
           "sliding axis: secant over the neighbouring nodes, or the spline derivative at the target (the paper)");
    a.integer("secant_span", secant_span, 1, 20, "nodes on each side that the secant spans");
    a.integer("samples", samples, 10, 100000, "spline samples for the closest-point search");
    a.real("frame_length", frame_length, "m", 0.005, 0.5, "axis length of frames drawn in debug pictures and the PLY");
    a.text("sliding", sliding, {"spline", "ridge"},
           "sliding axis: the spline's tangent (the paper), or along the local ridge crest where the cloth's height field "
           "has one (its principal curvature directions within ridge_radius; the jaws then close across the crest), the "
           "tangent elsewhere");
    a.real("ridge_radius", ridge_radius, "m", 0.005, 0.1,
           "radius (in the plane) of the height-field fit (the crest for sliding ridge; every frame's crest curvature across "
           "its jaws)");
    a.real("ridge_min_curvature", ridge_min_curvature, "1/m", 0.0, 1000.0,
           "sliding ridge: a crest needs a downward curvature across it of at least this (15/m: 1 cm of drop at 3.7 cm "
           "to the side), and at least twice the curvature along it (a dome or a flat patch keeps the tangent)");
  }
};
}  // namespace

class SplineFrames final : public Stage {
 public:
  static PluginInfo info() {
    return {"spline_frames",
            PluginKind::pose,
            "One grasp frame per spline control node: origin on the spline, sliding = tangent, approach = -plane normal",
            {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane, normal up"),
             port<SplineSet>("splines", "wrinkle splines"),
             port<ScalarField>("height", "height above the floor of every kept point (for the depth below the local top)"),
             port<PointMask>("inside", "the segmented cloth region (for the PLY and the local top)", true)},
            {port<PoseList>("poses", "candidate grasp frames, with spline id, height above floor, depth below the local top, crest curvature across the jaws")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = crease::read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const Plane& pl = ctx.input<Plane>("plane");
    const auto& splines = ctx.input<SplineSet>("splines").splines;
    const auto& height = ctx.input<ScalarField>("height").values;
    const PointMask* inside = ctx.optional_input<PointMask>("inside");
    std::vector<std::pair<Eigen::Vector3d, float>> top_pts;  // projected point, height
    for (std::size_t i = 0; i < c.size(); ++i)
      if (std::isfinite(height[i])) top_pts.emplace_back(pl.project(c.points[i].cast<double>()), height[i]);
    const double r2 = std::pow(p_.top_radius, 2);
    PoseList out;
    const bool secant = p_.tangent == "secant";
    const bool ridge = p_.sliding == "ridge";
    const std::size_t span = static_cast<std::size_t>(p_.secant_span);
    for (const auto& s : splines)
      for (std::size_t k = 0; k < s.nodes.size(); ++k) {
        const auto& node = s.nodes[k];
        double u = wrinkle::closest_parameter_projected(s, pl, node, static_cast<int>(p_.samples));
        Eigen::Vector3d pos = s.evaluate(u);
        // The interpolating spline's derivative wiggles between noisy nodes, most at the ends;
        // the secant over the neighbouring nodes is the tangent at the scale of the path.
        Eigen::Vector3d tangent = secant ? Eigen::Vector3d(s.evaluate(s.node_parameters[std::min(k + span, s.nodes.size() - 1)]) -
                                                           s.evaluate(s.node_parameters[k > span ? k - span : 0]))
                                         : s.derivative(u);
        tangent -= tangent.dot(pl.normal) * pl.normal;
        if (ridge)
          if (const auto crest = wrinkle::crest_direction(top_pts, pl, pl.project(pos), tangent, p_.ridge_radius, p_.ridge_min_curvature)) {
            tangent = *crest;
          }
        GraspPose g = GraspPose::from_axes(pos, -pl.normal, tangent);
        g.spline_id = s.id;
        g.height_above_floor_m = pl.signed_distance(pos);
        const Eigen::Vector3d q = pl.project(pos);
        float top = static_cast<float>(g.height_above_floor_m);
        for (const auto& [p, h] : top_pts)
          if ((p - q).squaredNorm() < r2) top = std::max(top, h);
        g.depth_below_top_m = top - g.height_above_floor_m;
        if (const auto H = wrinkle::height_hessian(top_pts, pl, q, g.closing_axis(), p_.ridge_radius)) g.crest_curvature_per_m = -(*H)(0, 0);
        g.score = g.height_above_floor_m;
        out.poses.push_back(g);
      }
    if (ctx.debug()) {
      if (auto K = estimate_pinhole(c)) {
        cv::Mat img = vis::depth_image(c);
        for (const auto& s : splines) {
          std::vector<Eigen::Vector3d> pts;
          for (int k = 0; k <= 100; ++k) pts.push_back(s.evaluate(k / 100.0));
          vis::draw_polyline(img, *K, pts, vis::palette(s.id), 3, false, 2);
        }
        for (const auto& g : out.poses) vis::draw_frame(img, *K, g, p_.frame_length);
        vis::save_png(ctx.debug_path("frames.png"), img);
      }
      ply::write_cloud_with_frames(ctx.debug_path("frames.ply"), c, inside ? inside->values : std::vector<std::uint8_t>{},
                                   out.poses, p_.frame_length);
    }
    bool none = out.poses.empty();
    ctx.output("poses", std::move(out));
    if (none) ctx.end_frame("nothing_to_grasp", "no spline gave a grasp frame");
  }

 private:
  Params p_;
};
CREASE_PLUGIN(SplineFrames)
