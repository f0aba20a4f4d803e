#include "gg/deform/adam.h"

#include <cmath>

namespace gg {

Adam::Adam(Eigen::Index rows, Eigen::Index cols, const AdamOptions& options)
    : options_(options), m_(Eigen::MatrixXd::Zero(rows, cols)), v_(Eigen::MatrixXd::Zero(rows, cols)) {}

void Adam::reset() {
  m_.setZero();
  v_.setZero();
  t_ = 0;
}

void Adam::step(Eigen::Ref<Eigen::MatrixXd> x, const Eigen::Ref<const Eigen::MatrixXd>& g) {
  ++t_;
  const double b1 = options_.beta1, b2 = options_.beta2;
  m_ = b1 * m_ + (1.0 - b1) * g;
  v_ = b2 * v_ + (1.0 - b2) * g.cwiseAbs2();
  const double c1 = 1.0 - std::pow(b1, t_);
  const double c2 = 1.0 - std::pow(b2, t_);
  const double step = options_.lr * std::sqrt(c2) / c1;
  x.array() -= step * m_.array() / (v_.array().sqrt() + options_.eps * std::sqrt(c2));
}

}  // namespace gg
