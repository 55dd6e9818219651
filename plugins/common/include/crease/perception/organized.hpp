#pragma once
// Image-space helpers for organised clouds: a metric radius becomes a pixel radius at the
// scene's typical depth, so neighbourhoods are windows of the organised image instead of kd-tree
// queries (Debian's PCL kd-tree costs ~1.5 us a query here; see the shared build notes).
#include <crease/types.hpp>

namespace crease::organized {

/// Median depth (z) of the valid points selected by `mask` (all valid points if mask is empty).
double median_depth(const Cloud& cloud, const std::vector<std::uint8_t>& mask = {});
/// Pixel radius covering `radius_m` at depth `depth_m` for focal length `focal_px` (>= 1).
int pixel_radius(double radius_m, double depth_m, double focal_px);
/// Focal length estimate in pixels (pinhole fit; 216 px = PicoFlexx when the fit fails).
double focal_px(const Cloud& cloud);
/// The pixel lattice that samples this cloud about as densely as the PicoFlexx (224x171, focal
/// 216.8 px) samples the same field of view: round(focal / 216.8), at least 1. 1 for the
/// PicoFlexx, 3 for a 640x480 sensor. Cues whose windows span many pixels evaluate them on it.
int resolution_lattice(double focal_px);

}  // namespace crease::organized
