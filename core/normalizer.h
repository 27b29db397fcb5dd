// Per-dimension affine normalisation z = (x - offset) / scale, fitted on
// training data. The assistance rate p is left untouched (offset 0, scale 1)
// so that it stays a probability for the BCE loss.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/episode.h"
#include "core/layout.h"

namespace assistopt::core {

class Normalizer {
 public:
  Normalizer() = default;
  // Identity normaliser for `dim` dimensions.
  explicit Normalizer(int dim);
  Normalizer(Eigen::VectorXd offset, Eigen::VectorXd scale);

  // Mean and standard deviation over every step of every episode; dimensions
  // whose deviation is below `min_scale` get scale 1 (a constant input carries
  // no information and must not be blown up).
  static Normalizer Fit(const Dataset& data, double min_scale = 1e-8);

  int dim() const { return static_cast<int>(offset_.size()); }
  const Eigen::VectorXd& offset() const { return offset_; }
  const Eigen::VectorXd& scale() const { return scale_; }

  // Row-wise on a T x dim matrix, or on one vector.
  StepMatrix Normalize(const StepMatrix& x) const;
  StepMatrix Denormalize(const StepMatrix& z) const;
  Eigen::VectorXd Normalize(const Eigen::VectorXd& x) const;
  Eigen::VectorXd Denormalize(const Eigen::VectorXd& z) const;

 private:
  Eigen::VectorXd offset_;
  Eigen::VectorXd scale_;
};

}  // namespace assistopt::core
