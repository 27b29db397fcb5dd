// The reports' number formats in one place, so every table prints a rate or a step count
// the same way: "49% [39, 59]" (a rate with its 95% interval, whole percent) and
// "43.1 [43.0, 43.2]" (a mean with its interval).
#pragma once

#include <cstdio>
#include <string>

namespace assistopt::experiments {

inline std::string PercentText(double rate) {
  char b[16];
  std::snprintf(b, sizeof(b), "%.0f%%", 100 * rate);
  return b;
}

inline std::string PercentCiText(double rate, double lower, double upper) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f]", 100 * rate, 100 * lower, 100 * upper);
  return b;
}

inline std::string MeanCiText(double mean, double lower, double upper) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", mean, lower, upper);
  return b;
}

}  // namespace assistopt::experiments
