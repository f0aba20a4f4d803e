#include "gg/geometry/massmatrix.h"

#include <Eigen/Geometry>

namespace gg {

Eigen::SparseMatrix<double> massmatrix(const Eigen::Ref<const MatX3d>& V,
                                       const Eigen::Ref<const MatX3i>& F, MassMatrixType type) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                  V.row(F(f, 2)).transpose()};
    const double dbl_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (!(dbl_area > 0.0)) continue;
    const double area = 0.5 * dbl_area;
    double share[3] = {area / 3.0, area / 3.0, area / 3.0};
    if (type == MassMatrixType::kVoronoi) {
      // dot[k] = (p_{k+1} - p_k)·(p_{k+2} - p_k); negative iff the corner k is obtuse.
      double dot[3];
      for (int k = 0; k < 3; ++k) dot[k] = (p[(k + 1) % 3] - p[k]).dot(p[(k + 2) % 3] - p[k]);
      int obtuse = -1;
      for (int k = 0; k < 3; ++k)
        if (dot[k] < 0.0) obtuse = k;
      if (obtuse >= 0) {
        for (int k = 0; k < 3; ++k) share[k] = (k == obtuse ? 0.5 : 0.25) * area;
      } else {
        // Circumcentric cell of corner k: (|e_kj|² cot(angle at l) + |e_kl|² cot(angle at j)) / 8.
        for (int k = 0; k < 3; ++k) {
          const int j = (k + 1) % 3, l = (k + 2) % 3;
          const double cot_j = dot[j] / dbl_area, cot_l = dot[l] / dbl_area;
          share[k] = ((p[j] - p[k]).squaredNorm() * cot_l + (p[l] - p[k]).squaredNorm() * cot_j) / 8.0;
        }
      }
    }
    for (int k = 0; k < 3; ++k) m(F(f, k)) += share[k];
  }
  Eigen::SparseMatrix<double> M(V.rows(), V.rows());
  M.reserve(Eigen::VectorXi::Ones(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) M.insert(i, i) = m(i);
  M.makeCompressed();
  return M;
}

}  // namespace gg
