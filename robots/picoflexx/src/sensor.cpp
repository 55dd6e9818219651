#include <crease/error.hpp>
#include <crease/picoflexx/sensor.hpp>

#include <opencv2/calib3d.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace crease::picoflexx {

const std::vector<UseCase>& use_cases() {
  // royale use cases of the PicoFlexx (hardware.md): phases, fps, max exposure (us).
  static const std::vector<UseCase> modes = {
      {"MODE_9_5FPS_2000", 9, 5, 2000},  {"MODE_9_10FPS_1000", 9, 10, 1000},
      {"MODE_9_15FPS_700", 9, 15, 700},  {"MODE_9_25FPS_450", 9, 25, 450},
      {"MODE_5_35FPS_600", 5, 35, 600},  {"MODE_5_45FPS_500", 5, 45, 500},
      {"MODE_MIXED_30_5", 9, 30, 1000}};
  return modes;
}

const UseCase& use_case(const std::string& name) {
  std::string known;
  for (const auto& m : use_cases()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw Error("unknown PicoFlexx use case '" + name + "'; known: " + known);
}

namespace {
constexpr double kReferenceAmplitude = 0.5;   // albedo 0.5, normal incidence, 0.5 m, reference mode
constexpr double kReferenceExposureUs = 2000;
// Amplitude-to-driver-units scales fitted to the bin recordings (intensity ~600, gray ~128 at
// ~0.58 m on cloth).
constexpr double kIntensityAtReference = 900;
constexpr double kGrayAtReference = 190;
}  // namespace

Sensor::Sensor(Intrinsics lens, NoiseModel noise, UseCase mode)
    : lens_(lens), noise_(noise), mode_(std::move(mode)) {
  if (lens_.width <= 0 || lens_.height <= 0 || lens_.fx <= 0 || lens_.fy <= 0)
    throw Error("PicoFlexx lens: width, height, fx and fy must be positive");
  const int n = lens_.width * lens_.height;
  std::vector<cv::Point2d> pixels(static_cast<std::size_t>(n)), normalised;
  for (int v = 0; v < lens_.height; ++v)
    for (int u = 0; u < lens_.width; ++u) pixels[static_cast<std::size_t>(v * lens_.width + u)] = {u + 0.0, v + 0.0};
  const cv::Matx33d K(lens_.fx, 0, lens_.cx, 0, lens_.fy, lens_.cy, 0, 0, 1);
  const cv::Vec<double, 5> D(lens_.k1, lens_.k2, lens_.p1, lens_.p2, lens_.k3);
  // The default 5 iterations leave ~0.1 px at the corners with this strong k2/k3.
  cv::undistortPoints(pixels, normalised, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  rays_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rays_[static_cast<std::size_t>(i)] = {normalised[static_cast<std::size_t>(i)].x, normalised[static_cast<std::size_t>(i)].y, 1.0};
}

Eigen::Vector2d Sensor::project(const Eigen::Vector3d& p) const {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double radial = 1 + lens_.k1 * r2 + lens_.k2 * r2 * r2 + lens_.k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * lens_.p1 * x * y + lens_.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + lens_.p1 * (r2 + 2 * y * y) + 2 * lens_.p2 * x * y;
  return {lens_.fx * xd + lens_.cx, lens_.fy * yd + lens_.cy};
}

std::vector<Sensor::Hit> Sensor::rasterise(const std::vector<MeshView>& meshes) const {
  const int W = lens_.width, H = lens_.height;
  std::vector<Hit> hits(static_cast<std::size_t>(W * H));
  for (auto& h : hits) h.z = std::numeric_limits<double>::infinity();
  for (const auto& mesh : meshes) {
    if (!mesh.vertices || !mesh.triangles) continue;
    const auto& V = *mesh.vertices;
    std::vector<Eigen::Vector2d> px(V.size());
    std::vector<char> front(V.size());
    for (std::size_t i = 0; i < V.size(); ++i) {
      front[i] = V[i].z() > noise_.min_range_m * 0.5;
      if (front[i]) px[i] = project(V[i]);
    }
    for (const auto& t : *mesh.triangles) {
      if (!front[t[0]] || !front[t[1]] || !front[t[2]]) continue;
      const auto &a = V[t[0]], &b = V[t[1]], &c = V[t[2]];
      // Pixel bounding box of the projected corners, widened for the lens curvature over
      // one triangle; coverage itself is decided by the exact ray test below.
      const double umin = std::min({px[t[0]].x(), px[t[1]].x(), px[t[2]].x()}) - 1.5;
      const double umax = std::max({px[t[0]].x(), px[t[1]].x(), px[t[2]].x()}) + 1.5;
      const double vmin = std::min({px[t[0]].y(), px[t[1]].y(), px[t[2]].y()}) - 1.5;
      const double vmax = std::max({px[t[0]].y(), px[t[1]].y(), px[t[2]].y()}) + 1.5;
      const int u0 = std::max(0, static_cast<int>(std::ceil(umin))), u1 = std::min(W - 1, static_cast<int>(std::floor(umax)));
      const int v0 = std::max(0, static_cast<int>(std::ceil(vmin))), v1 = std::min(H - 1, static_cast<int>(std::floor(vmax)));
      if (u0 > u1 || v0 > v1) continue;
      const Eigen::Vector3d e1 = b - a, e2 = c - a;
      Eigen::Vector3d n = e1.cross(e2);
      const double nn = n.norm();
      if (nn < 1e-14) continue;
      n /= nn;
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const std::size_t idx = static_cast<std::size_t>(v * W + u);
          const Eigen::Vector3d& d = rays_[idx];
          // Moller-Trumbore from the optical centre.
          const Eigen::Vector3d pvec = d.cross(e2);
          const double det = e1.dot(pvec);
          if (std::abs(det) < 1e-14) continue;
          const double inv = 1.0 / det;
          const Eigen::Vector3d tvec = -a;
          const double bu = tvec.dot(pvec) * inv;
          if (bu < -1e-9 || bu > 1 + 1e-9) continue;
          const Eigen::Vector3d qvec = tvec.cross(e1);
          const double bv = d.dot(qvec) * inv;
          if (bv < -1e-9 || bu + bv > 1 + 1e-9) continue;
          const double z = e2.dot(qvec) * inv;  // ray parameter = depth, since d.z() = 1
          if (z <= 0 || z >= hits[idx].z) continue;
          hits[idx].z = z;
          hits[idx].normal = n.dot(d) > 0 ? Eigen::Vector3d(-n) : n;
          hits[idx].albedo = mesh.albedo;
        }
    }
  }
  return hits;
}

std::vector<float> Sensor::ideal_depth(const std::vector<MeshView>& meshes) const {
  const auto hits = rasterise(meshes);
  std::vector<float> z(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i)
    z[i] = std::isfinite(hits[i].z) ? static_cast<float>(hits[i].z) : std::numeric_limits<float>::quiet_NaN();
  return z;
}

Cloud Sensor::render(const std::vector<MeshView>& meshes, std::uint64_t seed) const {
  const int W = lens_.width, H = lens_.height;
  const std::size_t n = static_cast<std::size_t>(W * H);
  const auto hits = rasterise(meshes);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Range along each ray and the amplitude the pixel receives.
  std::vector<double> range(n, std::numeric_limits<double>::quiet_NaN()), amplitude(n, 0.0);
  const double mode_gain = (mode_.max_exposure_us / kReferenceExposureUs) * (mode_.phases / 9.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double dn = rays_[i].norm();
    const double cosine = std::isfinite(hits[i].z) ? std::abs(hits[i].normal.dot(rays_[i] / dn)) : 0.0;
    if (!std::isfinite(hits[i].z)) continue;
    const double r = hits[i].z * dn;
    amplitude[i] = hits[i].albedo * cosine * (0.25 / (r * r)) * mode_gain;
    if (r < noise_.min_range_m || r > noise_.max_range_m) continue;
    if (std::acos(std::min(1.0, cosine)) > noise_.grazing_limit_rad) continue;
    range[i] = r;
  }

  // Depth-edge artefacts on the ideal ranges: some edge pixels are invalid, some mix fore-
  // and background (flying pixels), as the sensor integrates both inside one pixel.
  std::vector<double> measured = range;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * W + u);
      if (!std::isfinite(range[i])) continue;
      double jump = 0, other = std::numeric_limits<double>::quiet_NaN();
      bool open_edge = false;  // next to a pixel with no return
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const double rn = range[static_cast<std::size_t>(vv * W + uu)];
        if (!std::isfinite(rn)) { open_edge = true; continue; }
        if (std::abs(rn - range[i]) > jump) { jump = std::abs(rn - range[i]); other = rn; }
      }
      const double draw = uniform(rng), mix = uniform(rng);
      if (jump > noise_.edge_jump_m) {
        if (draw < noise_.edge_invalid_probability) measured[i] = std::numeric_limits<double>::quiet_NaN();
        else if (draw < noise_.edge_invalid_probability + noise_.flying_pixel_probability)
          measured[i] = range[i] + (other - range[i]) * (0.2 + 0.6 * mix);
      } else if (open_edge && draw < noise_.edge_invalid_probability) {
        measured[i] = std::numeric_limits<double>::quiet_NaN();
      }
    }

  Cloud cloud;
  cloud.width = static_cast<std::uint32_t>(W);
  cloud.height = static_cast<std::uint32_t>(H);
  cloud.frame_id = "pico_flexx_optical_frame";
  cloud.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  cloud.noise.assign(n, 0.0f);
  cloud.intensity.assign(n, 0.0f);
  cloud.gray.assign(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = amplitude[i];
    const double noise_draw = gauss(rng), drop = uniform(rng);
    cloud.intensity[i] = static_cast<float>(std::min(65535.0, std::round(kIntensityAtReference * a / kReferenceAmplitude)));
    cloud.gray[i] = static_cast<float>(std::min(255.0, std::round(kGrayAtReference * a / kReferenceAmplitude)));
    if (!std::isfinite(measured[i]) || a <= 0) continue;
    const double sigma = noise_.sigma_at_half_metre_m * std::sqrt(kReferenceAmplitude / a);
    if (sigma >= noise_.max_noise_m || drop < noise_.dropout_probability) continue;
    const double r = measured[i] + sigma * noise_draw;
    const Eigen::Vector3d p = rays_[i].normalized() * r;
    cloud.points[i] = p.cast<float>();
    cloud.noise[i] = static_cast<float>(sigma);
  }
  return cloud;
}

}  // namespace crease::picoflexx
