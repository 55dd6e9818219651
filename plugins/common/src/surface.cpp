#include <crease/perception/surface.hpp>

#include <crease/error.hpp>

#include <pcl/common/eigen.h>

#include <algorithm>
#include <limits>

namespace crease::surface {

namespace {
constexpr int kChannels = 10;  // n, x, y, z, xx, xy, xz, yy, yz, zz
}

void compute_edge_distance(const Cloud& c, float factor, SurfaceMoments& m) {
  const std::size_t W = c.width, H = c.height, n = c.size();
  m.depth_change_factor = factor;
  // Depth-change map and two-pass chamfer distance (1, 1.4), exactly as PCL builds them.
  std::vector<std::uint8_t> change(n, 255);
  for (std::size_t r = 0; r + 1 < H; ++r)
    for (std::size_t k = 0; k + 1 < W; ++k) {
      const std::size_t i = r * W + k;
      const float z = c.points[i].z(), zr = c.points[i + 1].z(), zd = c.points[i + W].z();
      const float limit = factor * (std::abs(z) + 1.0f) * 2.0f;
      if (std::fabs(z - zr) > limit || !std::isfinite(z) || !std::isfinite(zr)) change[i] = change[i + 1] = 0;
      if (std::fabs(z - zd) > limit || !std::isfinite(z) || !std::isfinite(zd)) change[i] = change[i + W] = 0;
    }
  auto& d = m.edge_distance;
  d.resize(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = change[i] == 0 ? 0.0f : static_cast<float>(W + H);
  for (std::size_t r = 1; r < H; ++r) {
    float* prev = &d[(r - 1) * W];
    float* cur = &d[r * W];
    for (std::size_t k = 1; k < W; ++k) {
      // PCL reads prev[k + 1] at the last column too (the next row's first cell); so do we.
      const float v = std::min(std::min(prev[k - 1] + 1.4f, prev[k] + 1.0f), std::min(cur[k - 1] + 1.0f, prev[k + 1] + 1.4f));
      if (v < cur[k]) cur[k] = v;
    }
  }
  for (std::ptrdiff_t r = static_cast<std::ptrdiff_t>(H) - 2; r >= 0; --r) {
    float* next = &d[(r + 1) * W];
    float* cur = &d[r * W];
    for (std::ptrdiff_t k = static_cast<std::ptrdiff_t>(W) - 2; k >= 0; --k) {
      const float lower_left = k > 0 ? next[k - 1] + 1.4f : (r + 1 < static_cast<std::ptrdiff_t>(H) ? d[r * W + W - 1] + 1.4f : 1e9f);
      const float v = std::min(std::min(lower_left, next[k] + 1.0f), std::min(cur[k + 1] + 1.0f, next[k + 1] + 1.4f));
      if (v < cur[k]) cur[k] = v;
    }
  }
}

void compute_moments(const Cloud& c, float factor, SurfaceMoments& m) {
  if (!c.organized()) throw InputError("surface moments need an organised cloud");
  const std::size_t W = c.width, H = c.height;
  m.width = c.width;
  m.height = c.height;
  // Reference: the mean of a sparse sample of valid points (keeps x, xx, ... small).
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  std::size_t nref = 0;
  for (std::size_t i = 0; i < c.size(); i += 17)
    if (c.valid(i)) ref += c.points[i].cast<double>(), ++nref;
  m.reference = nref ? Eigen::Vector3d(ref / static_cast<double>(nref)) : Eigen::Vector3d::Zero();
  const std::size_t stride = W + 1;
  m.integral.assign((H + 1) * stride * kChannels, 0.0);
  double* I = m.integral.data();
  for (std::size_t r = 0; r < H; ++r) {
    double row[kChannels] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    const double* above = I + (r * stride + 1) * kChannels;
    double* out = I + ((r + 1) * stride + 1) * kChannels;
    for (std::size_t k = 0; k < W; ++k, above += kChannels, out += kChannels) {
      const Eigen::Vector3f& p = c.points[r * W + k];
      if (std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z())) {
        const double x = p.x() - m.reference.x(), y = p.y() - m.reference.y(), z = p.z() - m.reference.z();
        row[0] += 1;
        row[1] += x, row[2] += y, row[3] += z;
        row[4] += x * x, row[5] += x * y, row[6] += x * z, row[7] += y * y, row[8] += y * z, row[9] += z * z;
      }
      for (int q = 0; q < kChannels; ++q) out[q] = above[q] + row[q];
    }
  }
  compute_edge_distance(c, factor, m);
}

void estimate(const Cloud& c, const SurfaceMoments& m, int window_px, std::vector<Eigen::Vector3f>* normals,
              std::vector<float>* curvature, const std::vector<std::uint8_t>* mask) {
  if (m.width != c.width || m.height != c.height || m.integral.size() != (c.height + 1) * (c.width + 1.0) * kChannels)
    throw StageError("surface moments are " + std::to_string(m.width) + " x " + std::to_string(m.height) + ", the cloud " +
                     std::to_string(c.width) + " x " + std::to_string(c.height));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t n = c.size();
  if (normals) normals->assign(n, Eigen::Vector3f::Constant(nan));
  if (curvature) curvature->assign(n, nan);
  if (mask && mask->size() != n) throw StageError("mask and cloud sizes differ");
  const float size = static_cast<float>(std::max(2, window_px));
  const int border = static_cast<int>(size), W = static_cast<int>(c.width), H = static_cast<int>(c.height);
  const std::size_t stride = static_cast<std::size_t>(W) + 1;
  const double* I = m.integral.data();
  auto cell = [&](int x, int y) { return I + (static_cast<std::size_t>(y) * stride + x) * kChannels; };
  for (int r = border; r < H - border; ++r)
    for (int k = border; k < W - border; ++k) {
      const std::size_t i = static_cast<std::size_t>(r) * W + k;
      if (!c.valid(i) || (mask && !(*mask)[i])) continue;
      const float smoothing = std::min(m.edge_distance[i], size);
      if (!(smoothing > 2.0f)) continue;
      const int w = static_cast<int>(smoothing), x0 = k - w / 2, y0 = r - w / 2;
      const double *a = cell(x0, y0), *b = cell(x0 + w, y0), *cc = cell(x0, y0 + w), *d = cell(x0 + w, y0 + w);
      double s[kChannels];
      for (int q = 0; q < kChannels; ++q) s[q] = d[q] + a[q] - b[q] - cc[q];
      if (s[0] <= 0) continue;
      const double inv = 1.0 / s[0];
      Eigen::Matrix3f cov;
      cov(0, 0) = static_cast<float>(s[4] - s[1] * s[1] * inv);
      cov(0, 1) = cov(1, 0) = static_cast<float>(s[5] - s[1] * s[2] * inv);
      cov(0, 2) = cov(2, 0) = static_cast<float>(s[6] - s[1] * s[3] * inv);
      cov(1, 1) = static_cast<float>(s[7] - s[2] * s[2] * inv);
      cov(1, 2) = cov(2, 1) = static_cast<float>(s[8] - s[2] * s[3] * inv);
      cov(2, 2) = static_cast<float>(s[9] - s[3] * s[3] * inv);
      float l0;
      if (normals) {
        Eigen::Vector3f v;
        pcl::eigen33(cov, l0, v);
        if (!std::isfinite(v.x())) continue;
        if (v.dot(c.points[i]) > 0) v = -v;  // face the camera at the origin
        (*normals)[i] = v.normalized();
      } else {
        Eigen::Vector3f roots;
        pcl::eigen33(cov, roots);
        l0 = roots(0);
      }
      if (curvature) (*curvature)[i] = l0 > 0 ? std::abs(l0 / cov.trace()) : 0.0f;
    }
}

Estimate integral_image(const Cloud& c, int window_px, float max_depth_change_factor) {
  SurfaceMoments m;
  compute_moments(c, max_depth_change_factor, m);
  Estimate e;
  estimate(c, m, window_px, &e.normals, &e.curvature);
  return e;
}

}  // namespace crease::surface
