#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/ports.hpp>
#include <crease/types.hpp>

#include <unsupported/Eigen/Splines>

#include <algorithm>
#include <cmath>
#include <limits>

namespace crease {

std::size_t Cloud::count_valid() const {
  std::size_t n = 0;
  for (const auto& p : points) n += std::isfinite(p.z()) && std::isfinite(p.x()) && std::isfinite(p.y());
  return n;
}

void Cloud::check() const {
  const std::string where = origin.empty() ? std::string("point cloud") : "'" + origin + "'";
  if (points.empty()) throw InputError(where + ": the point cloud is empty (0 points)");
  if (static_cast<std::size_t>(width) * height != points.size())
    throw InputError(where + ": width x height = " + std::to_string(width) + " x " +
                     std::to_string(height) + " does not match its " +
                     std::to_string(points.size()) + " points");
  for (const auto* f : {&noise, &intensity, &gray})
    if (!f->empty() && f->size() != points.size())
      throw InputError(where + ": a per-point field has " + std::to_string(f->size()) +
                       " values for " + std::to_string(points.size()) + " points");
  if (count_valid() == 0) throw InputError(where + ": no point of the cloud is finite (all NaN)");
}

void Plane::basis(Eigen::Vector3d& u, Eigen::Vector3d& v) const {
  Eigen::Vector3d a = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = (a - a.dot(normal) * normal).normalized();
  v = normal.cross(u);
}

std::size_t PointMask::count() const {
  std::size_t n = 0;
  for (auto v : values) n += v != 0;
  return n;
}

std::vector<std::vector<int>> Graph::adjacency() const {
  std::vector<std::vector<int>> adj(nodes.size());
  for (const auto& [a, b] : edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  return adj;
}

namespace {
using EigenSpline = Eigen::Spline<double, 3>;
EigenSpline to_eigen(const Spline& s) {
  EigenSpline::KnotVectorType knots(s.knots.size());
  for (size_t i = 0; i < s.knots.size(); ++i) knots(i) = s.knots[i];
  EigenSpline::ControlPointVectorType ctrl(3, s.control_points.size());
  for (size_t i = 0; i < s.control_points.size(); ++i) ctrl.col(i) = s.control_points[i];
  return EigenSpline(knots, ctrl);
}
}  // namespace

Eigen::Vector3d Spline::evaluate(double u) const {
  return to_eigen(*this)(std::clamp(u, 0.0, 1.0));
}
Eigen::Vector3d Spline::derivative(double u) const {
  auto d = to_eigen(*this).derivatives(std::clamp(u, 0.0, 1.0), 1);
  return d.col(1);
}

GraspPose GraspPose::from_axes(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                               const Eigen::Vector3d& sliding) {
  GraspPose g;
  g.position = position;
  Eigen::Vector3d z = approach.normalized();
  Eigen::Vector3d y = sliding - sliding.dot(z) * z;
  if (y.norm() < 1e-9) {  // sliding parallel to approach: pick any perpendicular axis
    Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    y = a - a.dot(z) * z;
  }
  y.normalize();
  g.rotation.col(0) = y.cross(z);
  g.rotation.col(1) = y;
  g.rotation.col(2) = z;
  return g;
}

const char* port_type_name(PortType t) {
  switch (t) {
    case PortType::cloud: return "cloud";
    case PortType::plane: return "plane";
    case PortType::scalar_field: return "scalar_field";
    case PortType::point_mask: return "point_mask";
    case PortType::normal_field: return "normal_field";
    case PortType::map2d: return "map2d";
    case PortType::polygon: return "polygon";
    case PortType::graph: return "graph";
    case PortType::splines: return "splines";
    case PortType::pose_list: return "pose_list";
    case PortType::grasp: return "grasp";
    case PortType::scalar: return "scalar";
    case PortType::joint_trajectory: return "joint_trajectory";
    case PortType::report: return "report";
    case PortType::transform: return "transform";
    case PortType::surface_moments: return "surface_moments";
    case PortType::scene: return "scene";
  }
  return "?";
}

PortType port_type_from_name(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(PortType::scene); ++i)
    if (name == port_type_name(static_cast<PortType>(i))) return static_cast<PortType>(i);
  throw Error("unknown port type '" + name + "'");
}

// A brute-force scan: a few dozen candidates over one 224 x 171 view need no search structure.
double fingertip_drop_m(const Cloud& cloud, const GraspPose& g, double jaw_reach, double finger_thickness, double pad_width) {
  constexpr double margin = 0.002;
  const double inner = jaw_reach - finger_thickness - margin, outer = jaw_reach + margin, half_width = pad_width / 2 + margin;
  const Eigen::Vector3d c = g.closing_axis(), s = g.sliding_axis(), a = g.approach_axis();
  double highest[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3d q = cloud.points[i].cast<double>() - g.position;
    const double across = q.dot(c);
    if (std::abs(q.dot(s)) > half_width || std::abs(across) < inner || std::abs(across) > outer) continue;
    double& h = highest[across > 0 ? 0 : 1];
    h = std::min(h, q.dot(a));  // the cloth nearest the finger along its descent
  }
  if (!std::isfinite(highest[0]) || !std::isfinite(highest[1])) return std::numeric_limits<double>::quiet_NaN();
  return std::min(highest[0], highest[1]);
}

std::optional<Pinhole> estimate_pinhole(const Cloud& cloud) {
  if (!cloud.organized()) return std::nullopt;
  // x/z = (c - cx)/fx  <=>  c = fx * (x/z) + cx : a line fit per axis.
  Eigen::Matrix2d Ax = Eigen::Matrix2d::Zero(), Ay = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bx = Eigen::Vector2d::Zero(), by = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  // Every 4th pixel of every 4th row: a line fit per axis needs few points (~2.4k of 224x171).
  const std::uint32_t step = cloud.size() >= 32000 ? 4 : 2;
  for (std::uint32_t r = 0; r < cloud.height; r += step)
    for (std::uint32_t c = 0; c < cloud.width; c += step) {
      const auto& p = cloud.points[r * cloud.width + c];
      if (!std::isfinite(p.z()) || p.z() <= 0) continue;
      Eigen::Vector2d ax(p.x() / p.z(), 1.0), ay(p.y() / p.z(), 1.0);
      Ax += ax * ax.transpose();
      bx += ax * (c + 0.5);
      Ay += ay * ay.transpose();
      by += ay * (r + 0.5);
      ++n;
    }
  if (n < 50) return std::nullopt;
  Eigen::Vector2d sx = Ax.ldlt().solve(bx), sy = Ay.ldlt().solve(by);
  Pinhole k;
  k.fx = sx(0);
  k.cx = sx(1);
  k.fy = sy(0);
  k.cy = sy(1);
  k.width = static_cast<int>(cloud.width);
  k.height = static_cast<int>(cloud.height);
  if (!(k.fx > 1 && k.fy > 1)) return std::nullopt;
  return k;
}

Eigen::Vector4d quaternion_xyzw(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  return {q.x(), q.y(), q.z(), q.w()};
}

void Report::set(const std::string& key, double value) {
  for (auto& [k, v] : numbers)
    if (k == key) { v = value; return; }
  numbers.emplace_back(key, value);
}

void Report::set_text(const std::string& key, const std::string& value) {
  for (auto& [k, v] : texts)
    if (k == key) { v = value; return; }
  texts.emplace_back(key, value);
}

const double* Report::number(const std::string& key) const {
  for (const auto& [k, v] : numbers)
    if (k == key) return &v;
  return nullptr;
}

}  // namespace crease
