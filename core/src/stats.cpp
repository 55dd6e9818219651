#include <crease/error.hpp>
#include <crease/stats.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace crease {

std::pair<double, double> wilson_interval(int k, int n, double z) {
  if (n < 0 || k < 0 || k > n) throw Error("wilson_interval: need 0 <= successes <= trials (got " + std::to_string(k) + " of " + std::to_string(n) + ")");
  if (n == 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace crease
