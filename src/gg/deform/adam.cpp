#include "gg/deform/adam.h"

#include <cmath>

#include "gg/core/parallel.h"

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
  const double c1 = 1.0 - std::pow(b1, t_);
  const double c2 = 1.0 - std::pow(b2, t_);
  const double step = options_.lr * std::sqrt(c2) / c1;
  const double eps = options_.eps * std::sqrt(c2);
  // One pass over the moments and the variables, element by element (the same arithmetic as the
  // textbook three-pass form), blocks of rows in parallel.
  const Eigen::Index rows = m_.rows();
  parallel_for(std::size_t(rows), [&](std::size_t b, std::size_t e) {
    for (Eigen::Index c = 0; c < m_.cols(); ++c) {
      double* m = m_.col(c).data();
      double* v = v_.col(c).data();
      for (Eigen::Index r = Eigen::Index(b); r < Eigen::Index(e); ++r) {
        const double gr = g(r, c);
        m[r] = b1 * m[r] + (1.0 - b1) * gr;
        v[r] = b2 * v[r] + (1.0 - b2) * (gr * gr);
        x(r, c) -= step * m[r] / (std::sqrt(v[r]) + eps);
      }
    }
  }, 16384);
}

}  // namespace gg
