// The reports' number formats in one place, so every table prints a rate or a step count
// the same way: "49% [39, 59]" (a rate with its 95% interval, whole percent) and
// "43.1 [43.0, 43.2]" (a mean with its interval).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace assistopt::experiments {

// A number with `decimals` digits after the point ("%.*f", any size: no fixed buffer).
inline std::string FixedText(double v, int decimals) {
  const int n = std::snprintf(nullptr, 0, "%.*f", decimals, v);
  std::string b(static_cast<size_t>(n > 0 ? n : 0) + 1, '\0');
  std::snprintf(b.data(), b.size(), "%.*f", decimals, v);
  b.pop_back();
  return b;
}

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

// The same from a written metrics object: metrics[key] and metrics[key + "_ci95"] (the JSON
// the reproduction and the sweep write); throws nlohmann::json::exception when one is missing.
inline std::string PercentCiText(const nlohmann::json& metrics, const std::string& key) {
  const nlohmann::json& ci = metrics.at(key + "_ci95");
  return PercentCiText(metrics.at(key).get<double>(), ci.at(0).get<double>(),
                       ci.at(1).get<double>());
}

inline std::string MeanCiText(double mean, double lower, double upper) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", mean, lower, upper);
  return b;
}

}  // namespace assistopt::experiments
