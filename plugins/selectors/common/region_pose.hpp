#pragma once
// Shared by the region-based baseline selectors: a full grasp frame at a chosen point
// (approach = -plane normal; sliding axis = principal direction of the local top: the
// neighbourhood points within 1 cm of the target's height, which on a ridge line up along its
// crest).
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <crease/error.hpp>

#include <Eigen/Eigenvalues>

#include <optional>
#include <string>

namespace crease::selectors {

inline std::vector<PortSpec> region_inputs() {
  return {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane, normal up"),
          port<ScalarField>("height", "height above the floor of the kept points"),
          port<PointMask>("cloth", "the cloth region (points high enough above the floor)")};
}
inline std::vector<PortSpec> grasp_outputs() { return {port<GraspPose>("grasp", "the chosen grasp frame")}; }
/// Selectors that choose among candidate frames also say how they rank the rest, best first
/// (the chosen one first), so a planner can fall back to the next when the arm cannot reach it.
inline std::vector<PortSpec> ranked_grasp_outputs() {
  return {port<GraspPose>("grasp", "the chosen grasp frame"),
          port<PoseList>("ranked", "the candidates that pass the selector's tests, best first (the chosen one first)")};
}

/// The region selectors' parameter (crease/param_struct.hpp): one declaration, shared.
struct RegionParams {
  double neighbourhood_radius = 0.03;
  template <class A>
  void describe(A& a) {
    a.real("neighbourhood_radius", neighbourhood_radius, "m", 0.005, 0.3,
           "radius of the neighbourhood whose principal direction sets the sliding axis");
  }
};

/// The region selectors' inputs, read once and checked to have one value per point.
struct RegionView {
  const Cloud& cloud;
  const Plane& plane;
  const std::vector<float>& height;
  const std::vector<std::uint8_t>& cloth;
  bool in_region(std::size_t i) const { return cloth[i] && std::isfinite(height[i]); }
};
inline RegionView region_view(StageContext& ctx, const std::string& stage) {
  RegionView r{ctx.input<Cloud>("cloud"), ctx.input<Plane>("plane"), ctx.input<ScalarField>("height").values,
               ctx.input<PointMask>("cloth").values};
  if (r.height.size() != r.cloud.size() || r.cloth.size() != r.cloud.size())
    throw Error(stage + ": height (" + std::to_string(r.height.size()) + ") and cloth (" + std::to_string(r.cloth.size()) +
                ") must have one value per point of the cloud (" + std::to_string(r.cloud.size()) + ")");
  return r;
}
/// The centroid of the region's points projected on the plane; nullopt for an empty region.
inline std::optional<Eigen::Vector3d> region_centroid(const RegionView& r) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i)
    if (r.in_region(i)) mean += r.plane.project(r.cloud.points[i].cast<double>()), ++n;
  if (n == 0) return std::nullopt;
  return mean / static_cast<double>(n);
}

inline GraspPose region_pose(const Cloud& c, const Plane& pl, const std::vector<float>& height,
                             const std::vector<std::uint8_t>& cloth, std::size_t target, double radius) {
  const Eigen::Vector3d p = c.points[target].cast<double>();
  const Eigen::Vector3d q = pl.project(p);
  const double h0 = height[target];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!cloth[i] || !std::isfinite(height[i]) || height[i] < h0 - 0.01) continue;
    Eigen::Vector3d r = pl.project(c.points[i].cast<double>());
    if ((r - q).norm() < radius) pts.push_back(r), mean += r;
  }
  Eigen::Vector3d u, v;
  pl.basis(u, v);
  Eigen::Vector3d sliding = u;
  if (pts.size() >= 3) {
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& r : pts) cov += (r - mean) * (r - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    sliding = es.eigenvectors().col(2);
  }
  GraspPose g = GraspPose::from_axes(p, -pl.normal, sliding);
  g.height_above_floor_m = h0;
  g.score = h0;
  return g;
}

inline void draw_choice(StageContext& ctx, const Cloud& c, const GraspPose& g) {
  if (!ctx.debug()) return;
  auto K = estimate_pinhole(c);
  if (!K) return;
  cv::Mat img = vis::depth_image(c);
  vis::draw_frame(img, *K, g, 0.06, 3, 3);
  vis::save_png(ctx.debug_path("grasp.png"), img);
}

}  // namespace crease::selectors
