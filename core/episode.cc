#include "core/episode.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace assistopt::core {

void Dataset::Validate() const {
  const int p = layout.p_index();
  for (size_t e = 0; e < episodes.size(); ++e) {
    const StepMatrix& x = episodes[e].x;
    if (x.cols() != layout.dim()) {
      std::ostringstream os;
      os << "episode " << e << " has " << x.cols() << " columns, layout has " << layout.dim()
         << " (" << layout.Describe() << ")";
      throw std::invalid_argument(os.str());
    }
    for (Eigen::Index t = 0; t < x.rows(); ++t) {
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        const double v = x(t, j);
        if (!std::isfinite(v) || (j == p && (v < 0.0 || v > 1.0))) {
          std::ostringstream os;
          os << "episode " << e << " step " << t << " column '" << layout.names()[j]
             << "' has invalid value " << v << (j == p ? " (p must be in [0, 1])" : "");
          throw std::invalid_argument(os.str());
        }
      }
    }
  }
}

long long Dataset::TotalSteps() const {
  long long n = 0;
  for (const auto& e : episodes) n += e.length();
  return n;
}

}  // namespace assistopt::core
