#pragma once
// The pmd PicoFlexx time-of-flight camera as a sensor model: lens (intrinsics + Brown-Conrady
// distortion), use cases (phases, frame rate, exposure), a depth-noise model and the artefacts
// the real device shows (invalid pixels at grazing angles and depth edges, flying pixels).
// It renders triangle meshes given in the camera optical frame (z forward, x right, y down)
// into an organised cloud with the real driver's fields (x y z noise intensity gray).
// Numbers: ../shared/docs/hardware.md (calibrated unit, pico_flexx ROS driver, recordings).
#include <crease/types.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace crease::picoflexx {

/// One of the camera's use cases (royale SDK names).
struct UseCase {
  std::string name;
  int phases = 9;
  double fps = 5;
  double max_exposure_us = 2000;
};
const std::vector<UseCase>& use_cases();
/// Throws Error listing the known names when `name` is not one.
const UseCase& use_case(const std::string& name);

/// Lens of one calibrated unit (hardware.md); the recordings fit fx ~ fy ~ 216.8, cx ~ 118.3.
struct Intrinsics {
  int width = 224, height = 171;
  double fx = 213.08, fy = 213.48, cx = 106.31, cy = 87.48;
  double k1 = 0.0656, k2 = -2.146, p1 = 0.0005, p2 = -0.0033, k3 = 3.229;
};

struct NoiseModel {
  /// Range noise std dev at 0.5 m, albedo 0.5, normal incidence, in MODE_9_5FPS_2000 (the
  /// recordings' median is ~1.6 mm at 0.45-0.6 m). Shot-noise limited: it grows as
  /// 1/sqrt(amplitude), i.e. linearly with range, and with shorter exposure / fewer phases.
  double sigma_at_half_metre_m = 0.0016;
  double max_noise_m = 0.07;          // the driver marks noisier points invalid
  double grazing_limit_rad = 1.40;    // incidence beyond this returns no valid depth
  double edge_jump_m = 0.03;          // a 4-neighbour this much farther makes a depth edge
  double edge_invalid_probability = 0.4;
  double flying_pixel_probability = 0.35;  // edge pixels mixed between fore- and background
  double dropout_probability = 0.001;      // random invalid pixels
  double min_range_m = 0.1, max_range_m = 4.0;
};

/// A triangle mesh in the camera optical frame, with a diffuse reflectivity in [0, 1].
struct MeshView {
  const std::vector<Eigen::Vector3d>* vertices = nullptr;
  const std::vector<Eigen::Vector3i>* triangles = nullptr;
  double albedo = 0.5;
};

class Sensor {
 public:
  Sensor(Intrinsics lens, NoiseModel noise, UseCase mode);
  /// Renders the meshes (z-buffer of per-pixel exact ray-triangle hits), then applies noise
  /// and artefacts drawn from `seed`: the same meshes and seed give a bit-identical cloud.
  Cloud render(const std::vector<MeshView>& meshes, std::uint64_t seed) const;
  /// Noise-free range image (NaN = no hit), for tests.
  std::vector<float> ideal_depth(const std::vector<MeshView>& meshes) const;
  /// Pixel (u, v) of a point in the optical frame, through the distortion model.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  /// Undistorted normalised ray (x/z, y/z, 1) of each pixel, row-major.
  const std::vector<Eigen::Vector3d>& rays() const { return rays_; }
  const Intrinsics& lens() const { return lens_; }
  const UseCase& mode() const { return mode_; }
  const NoiseModel& noise() const { return noise_; }

 private:
  struct Hit {
    double z = 0;           // along the optical axis (rays have z = 1)
    Eigen::Vector3d normal;
    double albedo = 0;
  };
  std::vector<Hit> rasterise(const std::vector<MeshView>& meshes) const;
  Intrinsics lens_;
  NoiseModel noise_;
  UseCase mode_;
  std::vector<Eigen::Vector3d> rays_;
};

}  // namespace crease::picoflexx
