#pragma once
// The wrinkle-path rules of the paper (section III-A), independent of how the graph is built.
#include <crease/types.hpp>
#include <optional>
#include <utility>
#include <vector>

namespace crease::wrinkle {

/// Von Mises pdf f(phi | mu, kappa) = exp(kappa cos(phi - mu)) / (2 pi I0(kappa)).
double von_mises(double phi, double mu, double kappa);

/// Angle in [0, pi] between d_l = prev - last and d_c = cand - last (pi = straight on).
double turn_angle(const Eigen::Vector3d& prev, const Eigen::Vector3d& last, const Eigen::Vector3d& cand);

struct PathRules {
  double mu = M_PI;
  double kappa = 1.0;
  double min_score = 0.0;  // growth stops when no candidate scores above this
};

/// Labels connected components in g (fills Node::component and component_count).
void label_components(Graph& g);

/// One path per component, grown from its most intense node: the two most intense neighbours
/// start two half-paths, each grows from its last node over neighbours not yet in the path by
/// intensity x von_mises(turn angle); the halves are merged at the start node. Positions used
/// for angles are the nodes' projected positions. Returns node indices per path.
std::vector<std::vector<int>> build_paths(const Graph& g, const PathRules& rules);

/// Degree-d interpolating B-spline (Eigen's SplineFitting, chord-length parameters) through
/// the points; the degree drops to points-1 when there are too few points.
Spline fit_spline(const std::vector<Eigen::Vector3d>& points, int degree, int id);

/// The Hessian of the cloth's height field at `q` (a point on `plane`): h = a u^2 + b uv + c v^2 +
/// d u + e v + f fitted by least squares to the `points` (projected on the plane, with their
/// height above it) within `radius` of q, in the basis (u along `first_axis` projected on the
/// plane, v = normal x u). Its (0,0) entry is the curvature along first_axis (negative: the
/// height falls away on both sides). nullopt with fewer than 12 points.
std::optional<Eigen::Matrix2d> height_hessian(const std::vector<std::pair<Eigen::Vector3d, float>>& points, const Plane& plane,
                                              const Eigen::Vector3d& q, const Eigen::Vector3d& first_axis, double radius);

/// The direction of the local ridge crest at `q` (a point on `plane`), when the cloth's height
/// field has one there: the eigenvectors of its height_hessian within `radius` are the principal
/// curvature directions. A crest curves down across it by at least `min_curvature` (1/m) and at
/// least twice as much as along it; a dome, a flat patch, a valley, or fewer than 12 points give
/// none. The direction is in the plane, on the side of `hint`.
std::optional<Eigen::Vector3d> crest_direction(const std::vector<std::pair<Eigen::Vector3d, float>>& points, const Plane& plane,
                                               const Eigen::Vector3d& q, const Eigen::Vector3d& hint, double radius,
                                               double min_curvature);

/// Parameter u in [0, 1] of the point of `s` closest to `p` after projection on `plane`.
double closest_parameter_projected(const Spline& s, const Plane& plane, const Eigen::Vector3d& p, int samples = 400);

}  // namespace crease::wrinkle
