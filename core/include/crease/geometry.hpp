#pragma once
// Small geometric helpers shared by plugins (header-light: Eigen only).
#include <crease/types.hpp>
#include <optional>

namespace crease {

/// Pinhole intrinsics (no distortion) recovered from an organised cloud by least squares on
/// x/z = (c - cx)/fx and y/z = (r - cy)/fy; nullopt if too few valid points.
struct Pinhole {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
};
std::optional<Pinhole> estimate_pinhole(const Cloud& cloud);

/// Rotation matrix -> quaternion (x, y, z, w) with w >= 0.
Eigen::Vector4d quaternion_xyzw(const Eigen::Matrix3d& r);

}  // namespace crease
