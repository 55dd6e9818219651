#include <crease/perception/surface.hpp>

#include <crease/error.hpp>

#include <pcl/common/eigen.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <limits>

namespace crease::surface {

namespace {
constexpr int kChannels = 10;  // n, x, y, z, xx, xy, xz, yy, yz, zz

// Smallest eigenvalue and unit eigenvector of a symmetric positive semi-definite 3x3 matrix;
// false when the matrix is too degenerate for the iteration (rank < 2) or l0 is not clearly
// the smallest.
bool smallest_eigenpair(const Eigen::Matrix3f& C, Eigen::Vector3f& v, float& l0) {
  // adj(M) of a symmetric M: its columns are cross products of M's rows, and for M = C - mu I
  // it is (l1 - mu)(l2 - mu) v0 v0^T + ...: a shift mu near l0 leaves almost only v0.
  auto adjugate = [](const Eigen::Matrix3f& M) {
    const float a = M(0, 0), b = M(0, 1), c = M(0, 2), d = M(1, 1), e = M(1, 2), f = M(2, 2);
    Eigen::Matrix3f A;
    A(0, 0) = d * f - e * e;
    A(0, 1) = A(1, 0) = c * e - b * f;
    A(0, 2) = A(2, 0) = b * e - c * d;
    A(1, 1) = a * f - c * c;
    A(1, 2) = A(2, 1) = b * c - a * e;
    A(2, 2) = a * d - b * b;
    return A;
  };
  const Eigen::Matrix3f A = adjugate(C);
  int k = 0;
  float best = A.col(0).squaredNorm();
  for (int j = 1; j < 3; ++j)
    if (A.col(j).squaredNorm() > best) best = A.col(j).squaredNorm(), k = j;
  const float scale = C.trace();
  if (!(best > 1e-12f * scale * scale * scale * scale)) return false;
  v = A.col(k) / std::sqrt(best);
  // Rayleigh-quotient iteration: cubic convergence, two steps from this start are enough.
  for (int step = 0; step < 2; ++step) {
    const float mu = v.dot(C * v);
    const Eigen::Vector3f w = adjugate(C - mu * Eigen::Matrix3f::Identity()) * v;
    const float n = w.norm();
    if (!(n > 1e-30f)) break;  // v is already an eigenvector
    v = w / n;
  }
  l0 = std::max(0.0f, v.dot(C * v));
  // Where l0 is not well below the other two (a noisy or sharply bent window), the iteration
  // may settle on the middle eigenvector: leave those to pcl::eigen33.
  if (!(l0 < 0.1f * (scale - l0))) return false;
  return std::isfinite(l0) && std::isfinite(v.x());
}}

void compute_edge_distance(const Cloud& c, float factor, SurfaceMoments& m) {
  // On the lattice image (every L-th pixel of both axes; the cloud itself for L = 1).
  const std::size_t L = static_cast<std::size_t>(std::max(1, m.lattice));
  const std::size_t W = (c.width + L - 1) / L, H = (c.height + L - 1) / L, n = W * H;
  // A cell's depth: the mean of its pixels (compute_moments), or the pixel itself at L = 1.
  auto z_at = [&](std::size_t r, std::size_t k) {
    return L == 1 || m.cell_depth.size() != n ? c.points[r * L * c.width + k * L].z() : m.cell_depth[r * W + k];
  };
  m.depth_change_factor = factor;
  // Depth-change map and two-pass chamfer distance (1, 1.4), exactly as PCL builds them.
  std::vector<std::uint8_t> change(n, 255);
  for (std::size_t r = 0; r + 1 < H; ++r)
    for (std::size_t k = 0; k + 1 < W; ++k) {
      const std::size_t i = r * W + k;
      const float z = z_at(r, k), zr = z_at(r, k + 1), zd = z_at(r + 1, k);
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
      const float lower_left = k > 0 ? next[k - 1] + 1.4f : d[r * W + W - 1] + 1.4f;  // PCL's next[-1]
      const float v = std::min(std::min(lower_left, next[k] + 1.0f), std::min(cur[k + 1] + 1.0f, next[k + 1] + 1.4f));
      if (v < cur[k]) cur[k] = v;
    }
  }
}

void compute_moments(const Cloud& c, float factor, SurfaceMoments& m, int lattice) {
  if (!c.organized()) throw InputError("surface moments need an organised cloud");
  m.width = c.width;
  m.height = c.height;
  m.lattice = std::max(1, lattice);
  const std::size_t L = static_cast<std::size_t>(m.lattice);
  const std::size_t W = (c.width + L - 1) / L, H = (c.height + L - 1) / L;
  // Reference: the mean of a sparse sample of valid points (keeps x, xx, ... small).
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  std::size_t nref = 0;
  for (std::size_t i = 0; i < c.size(); i += 17)
    if (c.valid(i)) ref += c.points[i].cast<double>(), ++nref;
  m.reference = nref ? Eigen::Vector3d(ref / static_cast<double>(nref)) : Eigen::Vector3d::Zero();
  // Block sums: every pixel's moments go to its lattice cell, so a window sums all the pixels it
  // covers (at every pixel's noise averaging) while the integral image has the lattice's size.
  std::vector<double> block(W * H * kChannels, 0.0);
  for (std::size_t r = 0; r < c.height; ++r) {
    double* brow = block.data() + (r / L) * W * kChannels;
    for (std::size_t k = 0; k < c.width; ++k) {
      const Eigen::Vector3f& p = c.points[r * c.width + k];
      if (!(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()))) continue;
      const double x = p.x() - m.reference.x(), y = p.y() - m.reference.y(), z = p.z() - m.reference.z();
      double* b = brow + (k / L) * kChannels;
      b[0] += 1;
      b[1] += x, b[2] += y, b[3] += z;
      b[4] += x * x, b[5] += x * y, b[6] += x * z, b[7] += y * y, b[8] += y * z, b[9] += z * z;
    }
  }
  // The depth of a cell (for the depth-change map): the mean of its valid pixels.
  m.cell_depth.resize(W * H);
  for (std::size_t i = 0; i < W * H; ++i) {
    const double* b = block.data() + i * kChannels;
    m.cell_depth[i] = b[0] > 0 ? static_cast<float>(b[3] / b[0] + m.reference.z()) : std::numeric_limits<float>::quiet_NaN();
  }
  const std::size_t stride = W + 1;
  m.integral.resize((H + 1) * stride * kChannels);  // every cell is written below: no zero fill
  double* I = m.integral.data();
  std::fill(I, I + stride * kChannels, 0.0);  // row 0
  for (std::size_t r = 1; r <= H; ++r) std::fill(I + r * stride * kChannels, I + (r * stride + 1) * kChannels, 0.0);  // column 0
  for (std::size_t r = 0; r < H; ++r) {
    double row[kChannels] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    const double* above = I + (r * stride + 1) * kChannels;
    double* out = I + ((r + 1) * stride + 1) * kChannels;
    const double* b = block.data() + r * W * kChannels;
    for (std::size_t k = 0; k < W; ++k, above += kChannels, out += kChannels, b += kChannels)
      for (int q = 0; q < kChannels; ++q) out[q] = above[q] + (row[q] += b[q]);
  }
  compute_edge_distance(c, factor, m);
}

void estimate(const Cloud& c, const SurfaceMoments& m, int window_px, std::vector<Eigen::Vector3f>* normals,
              std::vector<float>* curvature, const std::vector<std::uint8_t>* mask) {
  const int L = std::max(1, m.lattice);
  const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
  const int Wl = (W + L - 1) / L, Hl = (H + L - 1) / L;  // lattice image
  if (m.width != c.width || m.height != c.height || m.integral.size() != static_cast<std::size_t>(Hl + 1) * (Wl + 1) * kChannels)
    throw StageError("surface moments are " + std::to_string(m.width) + " x " + std::to_string(m.height) + ", the cloud " +
                     std::to_string(c.width) + " x " + std::to_string(c.height));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t n = c.size();
  if (normals) normals->assign(n, Eigen::Vector3f::Constant(nan));
  if (curvature) curvature->assign(n, nan);
  if (mask && mask->size() != n) throw StageError("mask and cloud sizes differ");
  // The window in lattice pixels; PCL's rules (border = window, shrink to the edge distance,
  // nothing at 2 or below) hold on the lattice image.
  // On a lattice, an odd number of cells, so that the window is centred on the cell's centre pixel.
  const int cells = L == 1 ? window_px : 2 * static_cast<int>(std::lround((static_cast<double>(window_px) / L - 1) / 2)) + 1;
  const float size = static_cast<float>(std::max(2, cells));
  const int border = static_cast<int>(size);
  const std::size_t stride = static_cast<std::size_t>(Wl) + 1;
  const double* I = m.integral.data();
  auto cell = [&](int x, int y) { return I + (static_cast<std::size_t>(y) * stride + x) * kChannels; };
  // With a lattice, windows are evaluated on lattice pixels near the mask, the rest filled in.
  std::vector<std::uint8_t> near;
  const std::vector<std::uint8_t>* eval_mask = mask;
  if (mask && L > 1) {
    cv::Mat in(H, W, CV_8U, const_cast<std::uint8_t*>(mask->data())), out;
    cv::dilate(in, out, cv::getStructuringElement(cv::MORPH_RECT, {2 * L + 1, 2 * L + 1}));
    near.assign(out.data, out.data + n);
    eval_mask = &near;
  }
  const int c0 = L / 2;  // a cell's estimate belongs to its centre pixel
  for (int r = border; r < Hl - border; ++r)
    for (int k = border; k < Wl - border; ++k) {
      if (r * L + c0 >= H || k * L + c0 >= W) continue;
      const std::size_t i = static_cast<std::size_t>(r * L + c0) * W + k * L + c0;
      if (!c.valid(i) || (eval_mask && !(*eval_mask)[i])) continue;
      const float smoothing = std::min(m.edge_distance[static_cast<std::size_t>(r) * Wl + k], size);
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
      // Smallest eigenpair by Rayleigh-quotient iteration on adjugates (smallest_eigenpair): no
      // cube root, arctangent or sine per pixel as in pcl::eigen33, the same answer where l0 is
      // clearly the smallest (the test holds it to PCL); the other windows go to pcl::eigen33.
      Eigen::Vector3f v;
      float l0;
      if (!smallest_eigenpair(cov, v, l0)) {
        if (normals) {
          pcl::eigen33(cov, l0, v);
        } else {
          Eigen::Vector3f roots;
          pcl::eigen33(cov, roots);
          l0 = roots(0);
        }
      }
      if (normals) {
        if (!std::isfinite(v.x())) continue;
        if (v.dot(c.points[i]) > 0) v = -v;  // face the camera at the origin
        (*normals)[i] = v.normalized();
      }
      if (curvature) (*curvature)[i] = l0 > 0 ? std::abs(l0 / cov.trace()) : 0.0f;
    }
  if (L == 1) return;
  // Fill-in: bilinear from the four lattice pixels around, those on the same surface (no depth
  // change between, PCL's rule) and defined; undefined where the lattice says a depth edge is.
  const float factor = m.depth_change_factor;
  for (int r = border * L; r < H - border * L; ++r)
    for (int k = border * L; k < W - border * L; ++k) {
      if (r % L == c0 && k % L == c0) continue;
      const std::size_t i = static_cast<std::size_t>(r) * W + k;
      const std::size_t own_cell = static_cast<std::size_t>(std::min(Hl - 1, r / L)) * Wl + std::min(Wl - 1, k / L);
      if (!c.valid(i) || (mask && !(*mask)[i]) || !(std::min(m.edge_distance[own_cell], size) > 2.0f)) continue;
      // The four cell centres around (r, k).
      const int r0 = std::max(0, (r - c0) / L) * L + c0, k0 = std::max(0, (k - c0) / L) * L + c0;
      const float fr = std::clamp(static_cast<float>(r - r0) / L, 0.0f, 1.0f), fk = std::clamp(static_cast<float>(k - k0) / L, 0.0f, 1.0f);
      const float z = c.points[i].z(), limit = factor * (std::abs(z) + 1.0f) * 2.0f;
      Eigen::Vector3f nsum = Eigen::Vector3f::Zero();
      float ksum = 0, wsum = 0;
      for (int dr = 0; dr < 2; ++dr)
        for (int dk = 0; dk < 2; ++dk) {
          const int rr = r0 + dr * L, kk = k0 + dk * L;
          if (rr >= H || kk >= W) continue;
          const std::size_t j = static_cast<std::size_t>(rr) * W + kk;
          const bool defined = normals ? std::isfinite((*normals)[j].x()) : std::isfinite((*curvature)[j]);
          if (!defined || !(std::fabs(c.points[j].z() - z) <= limit)) continue;
          const float w = (dr ? fr : 1 - fr) * (dk ? fk : 1 - fk) + 1e-6f;
          if (normals) nsum += w * (*normals)[j];
          if (curvature) ksum += w * (*curvature)[j];
          wsum += w;
        }
      if (wsum <= 0) continue;
      if (normals) {
        if (nsum.squaredNorm() <= 0) continue;
        (*normals)[i] = nsum.normalized();
      }
      if (curvature) (*curvature)[i] = ksum / wsum;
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
