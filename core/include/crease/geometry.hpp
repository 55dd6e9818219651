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

/// How far each open finger of a parallel gripper can go below a grasp's target, along its
/// approach axis, before it touches the cloud under its pad (the finger's footprint:
/// jaw_reach - finger_thickness to jaw_reach out along the closing axis, pad_width across, each
/// grown by 2 mm for the view's noise and the arm's error); the lesser of the two fingers. NaN
/// when a footprint holds no point (not seen: no evidence that the finger drops). Fingers that
/// land on the pile stop at the arm's press force above the planned depth, and the pads close
/// over the crest's top alone (docs/09, "Where the fingers land").
double fingertip_drop_m(const Cloud& cloud, const GraspPose& g, double jaw_reach, double finger_thickness, double pad_width);

/// Rotation matrix -> quaternion (x, y, z, w) with w >= 0.
Eigen::Vector4d quaternion_xyzw(const Eigen::Matrix3d& r);

}  // namespace crease
