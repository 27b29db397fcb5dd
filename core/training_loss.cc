#include "core/training_loss.h"

#include <cmath>

#include "core/lstm.h"

namespace assistopt::core {

bool LossWeights::IsValid(std::string* error) const {
  for (double a : {alpha_s, alpha_u, alpha_p}) {
    // 1e6 bounds them far beyond any use, below where the loss overflows (1e308 passed and
    // then failed as "learning_rate too large?", blaming another key).
    if (!(a >= 0.0 && a <= 1e6)) {
      if (error) *error = "loss weights alpha_s, alpha_u, alpha_p must lie in [0, 1e6]";
      return false;
    }
  }
  return true;
}

template <typename Scalar>
LossTerms TrainingLoss(
    const Layout& layout, const LossWeights& w,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& y, const Eigen::MatrixXd& target,
    const Eigen::VectorXd& mask,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* dy) {
  const Range s = layout.s(), u = layout.u();
  const int p = layout.p_index();
  const double n = mask.sum();
  LossTerms terms;
  if (dy) dy->setZero(y.rows(), y.cols());
  if (n <= 0.0) return terms;
  const double ns = n * std::max(1, s.size), nu = n * u.size;
  for (Eigen::Index col = 0; col < y.cols(); ++col) {
    if (mask[col] == 0.0) continue;
    double ss = 0.0;
    for (int k = s.begin; k < s.end(); ++k) {
      const double e = static_cast<double>(y(k, col)) - target(k, col);
      ss += e * e;
      if (dy) (*dy)(k, col) = static_cast<Scalar>(w.alpha_s * 2.0 * e / ns);
    }
    double su = 0.0;
    for (int k = u.begin; k < u.end(); ++k) {
      const double e = static_cast<double>(y(k, col)) - target(k, col);
      su += e * e;
      if (dy) (*dy)(k, col) = static_cast<Scalar>(w.alpha_u * 2.0 * e / nu);
    }
    const double z = static_cast<double>(y(p, col)), label = target(p, col);
    terms.s += ss;
    terms.u += su;
    terms.p += Softplus(z) - label * z;
    if (dy) (*dy)(p, col) = static_cast<Scalar>(w.alpha_p * (Sigmoid(z) - label) / n);
  }
  terms.s = s.size > 0 ? terms.s / ns : 0.0;
  terms.u /= nu;
  terms.p /= n;
  terms.total = w.alpha_s * terms.s + w.alpha_u * terms.u + w.alpha_p * terms.p;
  return terms;
}

template LossTerms TrainingLoss<double>(const Layout&, const LossWeights&, const Eigen::MatrixXd&,
                                        const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                        Eigen::MatrixXd*);
template LossTerms TrainingLoss<float>(const Layout&, const LossWeights&, const Eigen::MatrixXf&,
                                       const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                       Eigen::MatrixXf*);

}  // namespace assistopt::core
