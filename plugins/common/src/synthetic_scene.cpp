#include <crease/perception/synthetic_scene.hpp>

#include <random>

namespace crease::synthetic {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct HeightField {
  const SceneParams& p;
  Eigen::Isometry3d X_BW;  // world -> bin
  std::vector<Ridge> ridges;
  // World height of the surface at world (x, y); the bin walls are vertical so a height field
  // seen from above represents the scene exactly.
  double operator()(double x, double y) const {
    Eigen::Vector3d b = X_BW * Eigen::Vector3d(x, y, 0);
    const double hl = 0.5 * p.bin_length_m, hw = 0.5 * p.bin_width_m;
    if (!p.with_bin) return cloth(b.x(), b.y(), 0.0);
    double ax = std::abs(b.x()), ay = std::abs(b.y());
    if (ax > hl + p.wall_m || ay > hw + p.wall_m) return 0.0;       // ground
    if (ax > hl || ay > hw) return p.bin_height_m;                   // wall top (rim)
    return cloth(b.x(), b.y(), p.floor_thickness_m);
  }
  double cloth(double bx, double by, double floor) const {
    if (!p.with_cloth) return floor;
    double e = std::pow(bx / p.cloth_half_extent.x(), 2) + std::pow(by / p.cloth_half_extent.y(), 2);
    if (e > 1.0) return floor;
    double h = p.cloth_thickness_m * std::min(1.0, (1.0 - e) * 8.0);  // soft cloth edge
    for (const auto& r : ridges) {
      Eigen::Vector2d d(std::cos(r.angle_rad), std::sin(r.angle_rad));
      Eigen::Vector2d q = Eigen::Vector2d(bx, by) - r.centre;
      double along = q.dot(d), across = q.x() * d.y() - q.y() * d.x();
      double half = 0.5 * r.length_m;
      double end = std::abs(along) < half ? 1.0 : std::exp(-std::pow(std::abs(along) - half, 2) / (2 * r.width_m * r.width_m));
      h = std::max(h, p.cloth_thickness_m + r.height_m * end * std::exp(-across * across / (2 * r.width_m * r.width_m)));
    }
    return floor + h;
  }
};
}  // namespace

Scene render(const SceneParams& p) {
  Scene s;
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);

  s.X_WB = Eigen::Isometry3d::Identity();
  s.X_WB.translate(Eigen::Vector3d(p.bin_centre.x(), p.bin_centre.y(), 0));
  s.X_WB.rotate(Eigen::AngleAxisd(p.bin_yaw_rad, Eigen::Vector3d::UnitZ()));
  s.ridges = p.ridges;
  for (int k = 0; k < p.random_ridges; ++k) {
    Ridge r;
    r.centre = {(U(rng) - 0.5) * p.cloth_half_extent.x(), (U(rng) - 0.5) * p.cloth_half_extent.y()};
    r.angle_rad = U(rng) * M_PI;
    r.length_m = 0.08 + 0.12 * U(rng);
    r.height_m = 0.015 + 0.03 * U(rng);
    r.width_m = 0.008 + 0.008 * U(rng);
    s.ridges.push_back(r);
  }
  HeightField hf{p, s.X_WB.inverse(), s.ridges};
  s.floor_z_world = p.with_bin ? p.floor_thickness_m : 0.0;

  // Camera: above the bin centre + offset, looking down (optical z = -world z), tilted about x.
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(1, 0, 0);
  R_WC.col(1) = Eigen::Vector3d(0, -1, 0);
  R_WC.col(2) = Eigen::Vector3d(0, 0, -1);
  R_WC = R_WC * Eigen::AngleAxisd(p.camera_tilt_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  s.X_WC = Eigen::Isometry3d::Identity();
  s.X_WC.translate(Eigen::Vector3d(p.bin_centre.x() + p.camera_offset.x(), p.bin_centre.y() + p.camera_offset.y(),
                                   p.camera_height_m));
  s.X_WC.rotate(R_WC);
  const Eigen::Isometry3d X_CW = s.X_WC.inverse();
  for (const auto& r : s.ridges) {
    Eigen::Vector2d d(std::cos(r.angle_rad), std::sin(r.angle_rad));
    auto crest = [&](double t) {
      Eigen::Vector2d q = r.centre + t * d;
      Eigen::Vector3d w = s.X_WB * Eigen::Vector3d(q.x(), q.y(), 0);
      w.z() = hf(w.x(), w.y());
      return Eigen::Vector3d(X_CW * w);
    };
    s.crest_segments_camera.emplace_back(crest(-0.5 * r.length_m), crest(0.5 * r.length_m));
  }

  Cloud& c = s.cloud;
  c.width = static_cast<std::uint32_t>(p.width);
  c.height = static_cast<std::uint32_t>(p.height);
  c.frame_id = "pico_flexx_optical_frame";
  c.origin = "synthetic bin scene (seed " + std::to_string(p.seed) + ")";
  const std::size_t n = c.width * c.height;
  c.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  c.noise.assign(n, 0.f);
  c.intensity.assign(n, 0.f);
  c.gray.assign(n, 0.f);
  const double top = std::max(p.bin_height_m, 0.2) + 0.01;
  const Eigen::Vector3d o = s.X_WC.translation();
  for (int r = 0; r < p.height; ++r)
    for (int col = 0; col < p.width; ++col) {
      Eigen::Vector3d ray_c((col + 0.5 - p.cx) / p.fx, (r + 0.5 - p.cy) / p.fy, 1.0);
      Eigen::Vector3d ray = s.X_WC.linear() * ray_c.normalized();
      if (ray.z() >= -1e-3) continue;
      // March from the plane z = top down to the ground in 1.5 mm steps, then bisect.
      double t0 = (o.z() - top) / -ray.z(), t1 = o.z() / -ray.z() + 0.01;
      const double step = 0.0015;
      double prev = t0, hit = kNaN;
      for (double t = t0; t <= t1; t += step) {
        Eigen::Vector3d q = o + t * ray;
        if (q.z() <= hf(q.x(), q.y())) {
          double a = prev, b = t;
          for (int it = 0; it < 20; ++it) {
            double m = 0.5 * (a + b);
            Eigen::Vector3d qm = o + m * ray;
            (qm.z() <= hf(qm.x(), qm.y()) ? b : a) = m;
          }
          hit = 0.5 * (a + b);
          break;
        }
        prev = t;
      }
      if (!std::isfinite(hit)) continue;
      Eigen::Vector3d q = o + hit * ray;
      // Surface normal by central differences of the height field (vertical walls: grazing).
      const double e = 0.002;
      Eigen::Vector3d nrm(-(hf(q.x() + e, q.y()) - hf(q.x() - e, q.y())) / (2 * e),
                          -(hf(q.x(), q.y() + e) - hf(q.x(), q.y() - e)) / (2 * e), 1.0);
      nrm.normalize();
      double incidence = std::acos(std::clamp(-ray.dot(nrm), -1.0, 1.0));
      const std::size_t i = static_cast<std::size_t>(r) * c.width + col;
      double range = hit;
      double sigma = p.noise_at_half_metre_m * std::pow(range / 0.5, 2) / std::max(0.2, std::cos(incidence));
      if (incidence > p.grazing_limit_rad) continue;  // the sensor returns no confident depth
      double noisy = range + sigma * N(rng);
      Eigen::Vector3d pc = noisy * ray_c.normalized();
      c.points[i] = pc.cast<float>();
      c.noise[i] = static_cast<float>(sigma);
      double amp = 2000.0 * std::cos(incidence) / (range * range);
      c.intensity[i] = static_cast<float>(std::min(4000.0, amp));
      c.gray[i] = static_cast<float>(std::min(255.0, amp / 16.0));
    }
  // Flying pixels: at depth edges, pixels take a depth between the two sides.
  std::vector<Eigen::Vector3f> orig = c.points;
  for (int r = 1; r + 1 < p.height; ++r)
    for (int col = 1; col + 1 < p.width; ++col) {
      std::size_t i = static_cast<std::size_t>(r) * c.width + col;
      if (!std::isfinite(orig[i].z())) continue;
      float zr = orig[i + 1].z();
      if (std::isfinite(zr) && std::abs(zr - orig[i].z()) > 0.03f && U(rng) < 0.5) {
        float t = static_cast<float>(0.2 + 0.6 * U(rng));
        c.points[i] = orig[i] * (1 - t + t * zr / orig[i].z());
      }
    }
  return s;
}

}  // namespace crease::synthetic
