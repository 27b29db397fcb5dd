#include "core/intervals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace assistopt::core {

namespace {

// Continued fraction for the regularised incomplete beta (Lentz's method).
double BetaContinuedFraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-15) break;
  }
  return h;
}

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  }
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

double StudentTCdf(double t, double dof) {
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * RegularizedIncompleteBeta(0.5 * dof, 0.5, x);
  return t >= 0.0 ? 1.0 - tail : tail;
}

void CheckProbability(double probability, const char* what) {
  if (!(probability > 0.0 && probability < 1.0)) {
    std::ostringstream os;
    os << "core::" << what << ": probability " << probability << " outside (0, 1)";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

double NormalQuantile(double probability) {
  CheckProbability(probability, "NormalQuantile");
  // Bisection on erfc: slow but exact to double precision, and rarely called.
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double cdf = 0.5 * std::erfc(-mid / std::sqrt(2.0));
    (cdf < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double StudentTQuantile(double probability, double dof) {
  CheckProbability(probability, "StudentTQuantile");
  if (!(dof >= 1.0)) throw std::invalid_argument("core::StudentTQuantile: dof must be >= 1");
  double lo = -1e4, hi = 1e4;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, dof) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Interval WilsonInterval(int successes, int n, double confidence) {
  if (n <= 0) return {0.0, 1.0};
  if (successes < 0 || successes > n) {
    throw std::invalid_argument("core::WilsonInterval: successes must lie in [0, n]");
  }
  const double z = NormalQuantile(0.5 + 0.5 * confidence);
  const double phat = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (phat + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(phat * (1.0 - phat) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Interval MeanTInterval(const std::vector<double>& values, double confidence) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return {nan, nan};
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  if (values.size() < 2) return {mean, mean};
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1.0));
  const double half = StudentTQuantile(0.5 + 0.5 * confidence, n - 1.0) * sd / std::sqrt(n);
  return {mean - half, mean + half};
}

Spread SpreadOf(const std::vector<double>& per_group, double confidence) {
  Spread s;
  s.groups = static_cast<int>(per_group.size());
  s.mean_ci = MeanTInterval(per_group, confidence);
  if (per_group.empty()) {
    s.mean = s.min = s.max = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  s.mean = std::accumulate(per_group.begin(), per_group.end(), 0.0) /
           static_cast<double>(per_group.size());
  s.min = *std::min_element(per_group.begin(), per_group.end());
  s.max = *std::max_element(per_group.begin(), per_group.end());
  return s;
}

}  // namespace assistopt::core
