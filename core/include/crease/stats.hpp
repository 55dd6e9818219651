#pragma once
// Small statistics for benchmark reports.
#include <utility>

namespace crease {

/// Wilson score interval for a binomial proportion: `successes` of `trials`, normal quantile `z`
/// (1.96: 95%). Unlike the normal ("Wald") interval it stays inside [0, 1] and is not empty at 0
/// or n successes, which matters at benchmark sizes of 10-50 trials. {0, 1} for 0 trials.
std::pair<double, double> wilson_interval(int successes, int trials, double z = 1.96);

/// Two-sided exact sign test: the probability, under "neither is better" (each differing pair
/// goes either way with probability 1/2), of a split at least as uneven as `wins` : `losses`.
/// For paired benchmark comparisons (two variants on the same scenes, ties dropped). 1 for no
/// differing pair.
double sign_test_p(int wins, int losses);

}  // namespace crease
