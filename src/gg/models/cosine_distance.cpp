#include "gg/models/cosine_distance.h"

#include <algorithm>

#include "gg/core/errors.h"

namespace gg {

double cosine_distance_loss(const Eigen::Ref<const Eigen::MatrixXd>& E,
                            const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::MatrixXd* dL_dE) {
  if (E.rows() != T.rows() || E.cols() != T.cols() || E.rows() == 0)
    throw InvalidInputError("cosine_distance_loss: embeddings and targets must be N by D, N >= 1");
  constexpr double kEps = 1e-8;
  const double inv_n = 1.0 / double(E.rows());
  if (dL_dE) dL_dE->setZero(E.rows(), E.cols());
  double L = 0.0;
  for (Eigen::Index i = 0; i < E.rows(); ++i) {
    const double ne_raw = E.row(i).norm();
    const double ne = std::max(ne_raw, kEps), nt = std::max(T.row(i).norm(), kEps);
    const double dot = E.row(i).dot(T.row(i));
    const double c = dot / (ne * nt);
    L += (1.0 - c) * inv_n;
    if (!dL_dE) continue;
    // dc/dE_i = T_i / (ne nt) - c E_i / ne^2 (the second part vanishes where the norm is clamped).
    Eigen::RowVectorXd g = T.row(i) / (ne * nt);
    if (ne_raw > kEps) g -= c * E.row(i) / (ne * ne);
    dL_dE->row(i) = -inv_n * g;
  }
  return L;
}

}  // namespace gg
