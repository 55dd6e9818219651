#include <crease/geometry.hpp>
#include <crease/perception/organized.hpp>

#include <algorithm>

namespace crease::organized {

double median_depth(const Cloud& c, const std::vector<std::uint8_t>& mask) {
  // Every 3rd pixel: the median of ~13k depths of a 224x171 frame is as good, at a third of the cost.
  std::vector<float> z;
  z.reserve(c.size() / 3 + 1);
  for (std::size_t i = 0; i < c.size(); i += 3)
    if (c.valid(i) && (mask.empty() || mask[i])) z.push_back(c.points[i].z());
  if (z.empty()) return 1.0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

int pixel_radius(double radius_m, double depth_m, double focal_px) {
  return std::max(1, static_cast<int>(std::lround(radius_m * focal_px / std::max(0.05, depth_m))));
}

int resolution_lattice(double focal_px) { return std::max(1, static_cast<int>(std::lround(focal_px / 216.8))); }

double focal_px(const Cloud& c) {
  auto k = estimate_pinhole(c);
  return k ? 0.5 * (k->fx + k->fy) : 216.0;
}

}  // namespace crease::organized
