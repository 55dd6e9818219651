#include "wrinkle_path.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <crease/error.hpp>

#include <algorithm>
#include <boost/math/special_functions/bessel.hpp>
#include <queue>
#include <unsupported/Eigen/Splines>

namespace crease::wrinkle {

double von_mises(double phi, double mu, double kappa) {
  return std::exp(kappa * std::cos(phi - mu)) / (2.0 * M_PI * boost::math::cyl_bessel_i(0.0, kappa));
}

double turn_angle(const Eigen::Vector3d& prev, const Eigen::Vector3d& last, const Eigen::Vector3d& cand) {
  Eigen::Vector3d dl = prev - last, dc = cand - last;
  double nl = dl.norm(), nc = dc.norm();
  if (nl < 1e-12 || nc < 1e-12) return M_PI;
  return std::acos(std::clamp(dl.dot(dc) / (nl * nc), -1.0, 1.0));
}

void label_components(Graph& g) {
  auto adj = g.adjacency();
  for (auto& n : g.nodes) n.component = -1;
  int comp = 0;
  for (std::size_t s = 0; s < g.nodes.size(); ++s) {
    if (g.nodes[s].component >= 0) continue;
    std::queue<int> q;
    q.push(static_cast<int>(s));
    g.nodes[s].component = comp;
    while (!q.empty()) {
      int a = q.front();
      q.pop();
      for (int b : adj[a])
        if (g.nodes[b].component < 0) g.nodes[b].component = comp, q.push(b);
    }
    ++comp;
  }
  g.component_count = comp;
}

std::vector<std::vector<int>> build_paths(const Graph& g, const PathRules& rules) {
  auto adj = g.adjacency();
  std::vector<std::vector<int>> paths;
  for (int comp = 0; comp < g.component_count; ++comp) {
    int start = -1;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
      if (g.nodes[i].component == comp && (start < 0 || g.nodes[i].intensity > g.nodes[start].intensity)) start = static_cast<int>(i);
    if (start < 0) continue;
    std::vector<char> used(g.nodes.size(), 0);
    used[start] = 1;
    // The two most intense neighbours start the two half-paths.
    std::vector<int> nb = adj[start];
    std::sort(nb.begin(), nb.end(), [&](int a, int b) { return g.nodes[a].intensity > g.nodes[b].intensity; });
    std::vector<int> half[2] = {{start}, {start}};
    for (int h = 0; h < 2 && h < static_cast<int>(nb.size()); ++h) {
      half[h].push_back(nb[h]);
      used[nb[h]] = 1;
    }
    for (auto& path : half) {
      while (path.size() >= 2) {
        int last = path.back(), prev = path[path.size() - 2];
        int best = -1;
        double best_score = rules.min_score;
        for (int c : adj[last]) {
          if (used[c]) continue;
          double phi = turn_angle(g.nodes[prev].projected, g.nodes[last].projected, g.nodes[c].projected);
          double score = g.nodes[c].intensity * von_mises(phi, rules.mu, rules.kappa);
          if (score > best_score) best_score = score, best = c;
        }
        if (best < 0) break;  // every candidate scores zero (or none is left)
        used[best] = 1;
        path.push_back(best);
      }
    }
    // Merge at the start node: reverse(second half) + first half without its start.
    std::vector<int> merged(half[1].rbegin(), half[1].rend());
    merged.insert(merged.end(), half[0].begin() + 1, half[0].end());
    paths.push_back(std::move(merged));
  }
  return paths;
}

Spline fit_spline(const std::vector<Eigen::Vector3d>& points, int degree, int id) {
  if (points.size() < 2) throw Error("a spline needs at least two points");
  Spline s;
  s.id = id;
  s.degree = std::min<int>(degree, static_cast<int>(points.size()) - 1);
  s.nodes = points;
  Eigen::MatrixXd pts(3, points.size());
  for (std::size_t i = 0; i < points.size(); ++i) pts.col(i) = points[i];
  Eigen::RowVectorXd params;
  Eigen::ChordLengths(pts, params);
  auto sp = Eigen::SplineFitting<Eigen::Spline<double, 3>>::Interpolate(pts, s.degree, params);
  for (Eigen::Index i = 0; i < sp.knots().size(); ++i) s.knots.push_back(sp.knots()(i));
  for (Eigen::Index i = 0; i < sp.ctrls().cols(); ++i) s.control_points.push_back(sp.ctrls().col(i));
  for (Eigen::Index i = 0; i < params.size(); ++i) s.node_parameters.push_back(params(i));
  return s;
}

// A quadratic fit by least squares (Eigen's QR) rather than PCL's principal curvatures: those are
// of the surface normals over a neighbourhood, noisier at the PicoFlexx's 1.6 mm than heights.
std::optional<Eigen::Matrix2d> height_hessian(const std::vector<std::pair<Eigen::Vector3d, float>>& pts, const Plane& pl,
                                              const Eigen::Vector3d& q, const Eigen::Vector3d& first_axis, double radius) {
  const Eigen::Vector3d e1 = (first_axis - first_axis.dot(pl.normal) * pl.normal).normalized();
  const Eigen::Vector3d e2 = pl.normal.cross(e1);
  std::vector<Eigen::Matrix<double, 6, 1>> rows;
  std::vector<double> hs;
  const double r2 = radius * radius;
  for (const auto& [x, h] : pts) {
    const Eigen::Vector3d d = x - q;
    if (d.squaredNorm() > r2) continue;
    const double u = d.dot(e1), v = d.dot(e2);
    Eigen::Matrix<double, 6, 1> r;
    r << u * u, u * v, v * v, u, v, 1.0;
    rows.push_back(r);
    hs.push_back(h);
  }
  if (rows.size() < 12) return std::nullopt;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), 6);
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    b(static_cast<Eigen::Index>(i)) = hs[i];
  }
  const Eigen::VectorXd k = A.colPivHouseholderQr().solve(b);
  Eigen::Matrix2d H;
  H << 2 * k(0), k(1), k(1), 2 * k(2);
  return H;
}

std::optional<Eigen::Vector3d> crest_direction(const std::vector<std::pair<Eigen::Vector3d, float>>& pts, const Plane& pl,
                                               const Eigen::Vector3d& q, const Eigen::Vector3d& hint, double radius,
                                               double min_curvature) {
  const auto H = height_hessian(pts, pl, q, hint, radius);
  if (!H) return std::nullopt;
  const Eigen::Vector3d e1 = (hint - hint.dot(pl.normal) * pl.normal).normalized();
  const Eigen::Vector3d e2 = pl.normal.cross(e1);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(*H);  // eigenvalues ascending
  const double across = es.eigenvalues()(0), along = es.eigenvalues()(1);
  // A crest: curving down across it, and at least twice as much as along it (a dome, a flat
  // patch or a valley has no crest direction).
  if (!(across < -min_curvature) || !(across < 2 * along)) return std::nullopt;
  const Eigen::Vector2d w = es.eigenvectors().col(1);
  Eigen::Vector3d dir = w(0) * e1 + w(1) * e2;
  if (dir.dot(hint) < 0) dir = -dir;
  return dir;
}

double closest_parameter_projected(const Spline& s, const Plane& plane, const Eigen::Vector3d& p, int samples) {
  const Eigen::Vector3d target = plane.project(p);
  double best_u = 0, best_d = 1e30;
  for (int k = 0; k <= samples; ++k) {
    double u = static_cast<double>(k) / samples;
    double d = (plane.project(s.evaluate(u)) - target).squaredNorm();
    if (d < best_d) best_d = d, best_u = u;
  }
  return best_u;
}

}  // namespace crease::wrinkle
