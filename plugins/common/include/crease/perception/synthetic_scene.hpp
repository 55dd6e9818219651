#pragma once
// A procedural bin-of-clothes scene rendered as a PicoFlexx-like organised cloud, with its
// ground truth. Not physics (that is the simulated world's job): a height field of a bin with
// a cloth layer and Gaussian ridges, ray-cast from a pinhole camera, with depth-dependent noise
// and invalid pixels at grazing angles. Deterministic for a given seed. Used as the built-in
// default input and by tests that need a scene with known wrinkles.
#include <crease/types.hpp>
#include <cstdint>
#include <vector>

namespace crease::synthetic {

struct Ridge {
  Eigen::Vector2d centre;     // world xy (m), relative to the bin centre
  double angle_rad = 0;       // direction of the crest line in the world xy plane
  double length_m = 0.2;
  double height_m = 0.03;     // crest above the cloth layer
  double width_m = 0.012;     // Gaussian sigma across the crest
};

struct SceneParams {
  bool with_bin = true;
  bool with_cloth = true;
  double bin_length_m = 0.50, bin_width_m = 0.38, bin_height_m = 0.12, wall_m = 0.015;
  double bin_yaw_rad = 0.2;
  Eigen::Vector2d bin_centre = Eigen::Vector2d::Zero();
  double floor_thickness_m = 0.004;
  double cloth_thickness_m = 0.006;
  Eigen::Vector2d cloth_half_extent = {0.17, 0.12};  // cloth blob (ellipse) half axes, bin frame
  std::vector<Ridge> ridges;                          // empty + random_ridges > 0 = random
  int random_ridges = 0;
  double camera_height_m = 0.60;   // above the ground
  double camera_tilt_rad = 0.05;   // about the camera x axis
  Eigen::Vector2d camera_offset = {0.0, 0.0};
  double noise_at_half_metre_m = 0.0016;  // std dev; grows with distance squared
  double grazing_limit_rad = 1.40;        // invalid beyond this incidence angle
  std::uint64_t seed = 1;
  // PicoFlexx intrinsics fitted from the recordings (shared/docs/hardware.md).
  int width = 224, height = 171;
  double fx = 216.8, fy = 216.8, cx = 118.3, cy = 87.0;
};

struct Scene {
  Cloud cloud;                         // optical frame of the camera
  Eigen::Isometry3d X_WC;              // camera in world (world: ground z = 0, z up)
  std::vector<Ridge> ridges;           // as placed (bin frame)
  Eigen::Isometry3d X_WB;              // bin centre on the ground, z up, x along its length
  /// Ridge crest segment endpoints in the camera frame (for tests): per ridge, (a, b).
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> crest_segments_camera;
  double floor_z_world = 0;            // bin floor top (world z)
};

Scene render(const SceneParams& p);

}  // namespace crease::synthetic
