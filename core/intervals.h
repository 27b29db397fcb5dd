// 95% intervals shared by the experiments' tables: Wilson score intervals for rates and
// Student t intervals for means (the toy game's table, the washing ablation).
#pragma once

#include <vector>

namespace assistopt::core {

struct Interval {
  double lower = 0.0;
  double upper = 0.0;
};

// Wilson score interval for `successes` out of `n` at the given two-sided
// confidence (0.95 -> z = 1.959964). n = 0 gives [0, 1].
Interval WilsonInterval(int successes, int n, double confidence = 0.95);

// Two-sided Student t interval for the mean of `values`; fewer than two values
// give [mean, mean] (NaN for none).
Interval MeanTInterval(const std::vector<double>& values, double confidence = 0.95);

// How a figure varies between independent groups (datasets, say): one value per
// group. The interval is the t interval of the group mean (n - 1 degrees of
// freedom), the honest one when the groups, not the episodes, are the samples.
struct Spread {
  int groups = 0;
  double mean = 0.0;
  double min = 0.0, max = 0.0;
  Interval mean_ci;  // [mean, mean] for one group, NaN for none
};
Spread SpreadOf(const std::vector<double>& per_group, double confidence = 0.95);

// The q-quantile of a sample (q in [0, 1]): linear interpolation between its order
// statistics at q * (n - 1). Throws std::invalid_argument on an empty sample or q outside
// [0, 1]. Compiled without FP contraction (sample_quantile.cc).
double SampleQuantile(std::vector<double> values, double q);

// Quantile of Student's t with `dof` degrees of freedom (dof >= 1), e.g.
// StudentTQuantile(0.975, 4) = 2.776445. Throws std::invalid_argument outside (0, 1).
double StudentTQuantile(double probability, double dof);
// Quantile of the standard normal.
double NormalQuantile(double probability);

}  // namespace assistopt::core
