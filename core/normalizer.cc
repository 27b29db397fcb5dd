#include "core/normalizer.h"

#include <cmath>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::core {

Normalizer::Normalizer(int dim)
    : offset_(Eigen::VectorXd::Zero(dim)), scale_(Eigen::VectorXd::Ones(dim)) {}

Normalizer::Normalizer(Eigen::VectorXd offset, Eigen::VectorXd scale)
    : offset_(std::move(offset)), scale_(std::move(scale)) {
  if (offset_.size() != scale_.size())
    throw std::invalid_argument("normalizer: offset and scale sizes differ");
  for (Eigen::Index i = 0; i < scale_.size(); ++i) {
    if (!(scale_[i] > 0.0) || !std::isfinite(scale_[i]) || !std::isfinite(offset_[i])) {
      throw std::invalid_argument("normalizer: dimension " + std::to_string(i) +
                                  " has invalid scale " + core::NumberText(scale_[i]));
    }
  }
}

Normalizer Normalizer::Fit(const Dataset& data, double min_scale) {
  const int dim = data.layout.dim();
  const long long n = data.TotalSteps();
  if (n == 0) throw std::invalid_argument("normalizer: cannot fit on an empty dataset");
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(dim);
  for (const auto& e : data.episodes) sum += e.x.colwise().sum().transpose();
  const Eigen::VectorXd mean = sum / static_cast<double>(n);
  Eigen::VectorXd sq = Eigen::VectorXd::Zero(dim);
  for (const auto& e : data.episodes) {
    sq += (e.x.rowwise() - mean.transpose()).array().square().matrix().colwise().sum().transpose();
  }
  Eigen::VectorXd scale = (sq / static_cast<double>(n)).cwiseSqrt();
  Eigen::VectorXd offset = mean;
  for (int i = 0; i < dim; ++i) {
    if (!(scale[i] >= min_scale)) scale[i] = 1.0;
  }
  const int p = data.layout.p_index();
  offset[p] = 0.0;
  scale[p] = 1.0;
  return Normalizer(offset, scale);
}

StepMatrix Normalizer::Normalize(const StepMatrix& x) const {
  return ((x.rowwise() - offset_.transpose()).array().rowwise() / scale_.transpose().array())
      .matrix();
}
StepMatrix Normalizer::Denormalize(const StepMatrix& z) const {
  return ((z.array().rowwise() * scale_.transpose().array()).rowwise() +
          offset_.transpose().array())
      .matrix();
}
Eigen::VectorXd Normalizer::Normalize(const Eigen::VectorXd& x) const {
  return ((x - offset_).array() / scale_.array()).matrix();
}
Eigen::VectorXd Normalizer::Denormalize(const Eigen::VectorXd& z) const {
  return (z.array() * scale_.array()).matrix() + offset_;
}

}  // namespace assistopt::core
