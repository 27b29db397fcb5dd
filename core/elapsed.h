// Seconds since a steady-clock time point: the "seconds" fields of the records and reports
// (experiments, the washing controller, the recovery motions).
#pragma once

#include <chrono>

namespace assistopt::core {

inline double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace assistopt::core
