// The reports' number formats in one place, so every table prints a rate or a step count
// the same way: "49% [39, 59]" (a rate with its 95% interval, whole percent) and
// "43.1 [43.0, 43.2]" (a mean with its interval).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "core/message.h"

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

// A rate read back from a written result: `value` (named `name` in the message) when it is a
// number in [0, 1]; else throws std::invalid_argument (a corrupt or hand-edited result file:
// 1e308 printed as "inf%", -5 as "-500%").
inline double RateValue(const nlohmann::json& value, const std::string& name) {
  if (!value.is_number() || !(value.get<double>() >= 0 && value.get<double>() <= 1)) {
    throw std::invalid_argument(name + " = " + core::ClipForMessage(value.dump(), 40) +
                                " is not a rate in [0, 1]");
  }
  return value.get<double>();
}

// The same from a written metrics object: metrics[key] and metrics[key + "_ci95"] (the JSON
// the reproduction and the sweep write); throws nlohmann::json::exception when one is missing
// and std::invalid_argument (RateValue) when one is not a rate.
inline std::string PercentCiText(const nlohmann::json& metrics, const std::string& key) {
  const nlohmann::json& ci = metrics.at(key + "_ci95");
  const double rate = RateValue(metrics.at(key), key);
  const double lower = RateValue(ci.at(0), key + "_ci95[0]");
  const double upper = RateValue(ci.at(1), key + "_ci95[1]");
  // A Wilson interval holds its rate ("100% [90, 10]" was printed: hostile input); 1e-9 for
  // its rounding (an upper bound of 0.9999999999999999 for a rate of 1).
  if (!(lower <= rate + 1e-9 && rate <= upper + 1e-9))
    throw std::invalid_argument(key + "_ci95 = " + core::ClipForMessage(ci.dump(), 60) +
                                " does not hold " + key + " = " +
                                core::ClipForMessage(metrics.at(key).dump(), 40));
  return PercentCiText(rate, lower, upper);
}

inline std::string MeanCiText(double mean, double lower, double upper) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", mean, lower, upper);
  return b;
}

}  // namespace assistopt::experiments
