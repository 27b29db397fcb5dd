// core::SampleQuantile (declared in core/intervals.h). A file of its own so that it is
// compiled without FP contraction (core/CMakeLists.txt) like the robot libraries that call
// it: the washing labeller's thresholds were computed with exactly this arithmetic, and an
// FMA here would move them, and every committed washing result, by rounding.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/intervals.h"

namespace assistopt::core {

double SampleQuantile(std::vector<double> values, double q) {
  if (values.empty()) throw std::invalid_argument("core::SampleQuantile: empty sample");
  if (!(q >= 0.0 && q <= 1.0)) {
    std::ostringstream os;
    os << "core::SampleQuantile: q = " << q << " outside [0, 1]";
    throw std::invalid_argument(os.str());
  }
  std::sort(values.begin(), values.end());
  const double pos = q * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - lo) * (values[hi] - values[lo]);
}

}  // namespace assistopt::core
