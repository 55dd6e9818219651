#pragma once
// Small statistics for benchmark reports.
#include <utility>

namespace crease {

/// Wilson score interval for a binomial proportion: `successes` of `trials`, normal quantile `z`
/// (1.96: 95%). Unlike the normal ("Wald") interval it stays inside [0, 1] and is not empty at 0
/// or n successes, which matters at benchmark sizes of 10-50 trials. {0, 1} for 0 trials.
std::pair<double, double> wilson_interval(int successes, int trials, double z = 1.96);

}  // namespace crease
