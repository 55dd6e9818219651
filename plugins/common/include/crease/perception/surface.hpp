#pragma once
// Per-pixel surface properties of an organised cloud from integral images of its point moments.
//
// The estimate follows PCL's IntegralImageNormalEstimation (COVARIANCE_MATRIX, border policy
// "ignore", no depth-dependent smoothing): the same depth-change map, chamfer distance map,
// window sizes and pcl::eigen33 per pixel, and tests hold it to PCL's output. It is written here
// instead of calling PCL because PCL rebuilds its integral images for every window size and
// allocates them on every call: with one moment image shared by the normals and the curvature
// cue (SurfaceMoments, a port), both cost one pass over the cloud, and the covariance is formed
// in double about a reference point instead of PCL's float cancellation of raw sums.
#include <crease/types.hpp>

namespace crease::surface {

/// Fills `m` from `cloud` (its buffers are reused when the size is unchanged). Pixels whose
/// depth differs from a neighbour's by more than factor * (|z| + 1) * 2 (PCL's rule) are depth
/// changes; invalid pixels are too. `lattice` > 1 sums the moments of lattice x lattice pixel
/// cells (for sensors with pixels much finer than the cue windows: 640x480): windows are then
/// evaluated per cell, at its centre pixel, at the cost they have at 224x171, and still average
/// every pixel they cover.
void compute_moments(const Cloud& cloud, float depth_change_factor, SurfaceMoments& m, int lattice = 1);

/// Recomputes only m.edge_distance for another depth-change factor.
void compute_edge_distance(const Cloud& cloud, float depth_change_factor, SurfaceMoments& m);

/// Normal (unit, facing the camera at the origin) and/or surface variation l0 / (l0 + l1 + l2)
/// of a window_px x window_px window around each pixel, shrunk at depth edges; NaN where
/// undefined, within window_px of the image border, or outside `mask` (when given). Either
/// output may be null. Outputs are resized to the cloud's size. With a lattice (m.lattice > 1)
/// the windows (window_px in cloud pixels) are evaluated on lattice pixels and the others are
/// filled bilinearly from the lattice pixels around them on the same surface.
void estimate(const Cloud& cloud, const SurfaceMoments& m, int window_px, std::vector<Eigen::Vector3f>* normals,
              std::vector<float>* curvature, const std::vector<std::uint8_t>* mask = nullptr);


struct Estimate {
  std::vector<Eigen::Vector3f> normals;  // unit, facing the camera; NaN where undefined
  std::vector<float> curvature;          // surface variation l0 / (l0 + l1 + l2); NaN where undefined
};
/// One-shot: moments, then both properties for one window.
Estimate integral_image(const Cloud& cloud, int window_px, float max_depth_change_factor = 0.02f);

/// Inclination (angle from `up`, rad) and azimuth (around `up`, rad in [-pi, pi)) of a normal.
inline void spherical(const Eigen::Vector3f& n, const Eigen::Vector3f& up, const Eigen::Vector3f& u,
                      const Eigen::Vector3f& v, float& inclination, float& azimuth) {
  inclination = std::acos(std::clamp(n.dot(up), -1.0f, 1.0f));
  azimuth = std::atan2(n.dot(v), n.dot(u));
}

}  // namespace crease::surface
