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

double sign_test_p(int wins, int losses) {
  if (wins < 0 || losses < 0) throw Error("sign_test_p: need non-negative counts (got " + std::to_string(wins) + " and " + std::to_string(losses) + ")");
  const int n = wins + losses, k = std::min(wins, losses);
  if (n == 0) return 1.0;
  // Sum of C(n, i) / 2^n for i <= k, in logs so that n in the thousands does not overflow.
  double tail = 0;
  for (int i = 0; i <= k; ++i) tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  return std::min(1.0, 2 * tail);
}

}  // namespace crease
