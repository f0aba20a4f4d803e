// Adam (Kingma & Ba) on a dense parameter block, with a step size that the caller may change (the
// deformer halves it after a NaN rollback) and a state that can be saved and restored.
#pragma once

#include <Eigen/Core>

namespace gg {

struct AdamOptions {
  double lr = 1e-2;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

class Adam {
 public:
  Adam(Eigen::Index rows, Eigen::Index cols, const AdamOptions& options = {});
  // x <- x - lr * m_hat / (sqrt(v_hat) + eps), with g the gradient at x.
  void step(Eigen::Ref<Eigen::MatrixXd> x, const Eigen::Ref<const Eigen::MatrixXd>& g);
  void set_lr(double lr) { options_.lr = lr; }
  double lr() const { return options_.lr; }
  int steps() const { return t_; }
  void reset();

 private:
  AdamOptions options_;
  Eigen::MatrixXd m_, v_;
  int t_ = 0;
};

}  // namespace gg
