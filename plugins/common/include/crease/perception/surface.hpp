#pragma once
// Per-pixel surface properties of an organised cloud from integral images (PCL
// IntegralImageNormalEstimation): ~2-5 ms a frame against 140-230 ms for kd-tree normals here.
#include <crease/types.hpp>

namespace crease::surface {

struct Estimate {
  std::vector<Eigen::Vector3f> normals;  // unit, facing the camera; NaN where undefined
  std::vector<float> curvature;          // surface variation l0 / (l0 + l1 + l2); NaN where undefined
};
/// Covariance of a window_px x window_px neighbourhood (depth-dependent smoothing, depth
/// changes above max_depth_change_factor * z break the neighbourhood).
Estimate integral_image(const Cloud& cloud, int window_px, float max_depth_change_factor = 0.02f);

/// Inclination (angle from `up`, rad) and azimuth (around `up`, rad in [-pi, pi)) of a normal.
inline void spherical(const Eigen::Vector3f& n, const Eigen::Vector3f& up, const Eigen::Vector3f& u,
                      const Eigen::Vector3f& v, float& inclination, float& azimuth) {
  inclination = std::acos(std::clamp(n.dot(up), -1.0f, 1.0f));
  azimuth = std::atan2(n.dot(v), n.dot(u));
}

}  // namespace crease::surface
