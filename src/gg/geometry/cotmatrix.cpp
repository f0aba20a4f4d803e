#include "gg/geometry/cotmatrix.h"

#include <Eigen/Geometry>

#include <vector>

namespace gg {

Eigen::SparseMatrix<double> cotmatrix(const Eigen::Ref<const MatX3d>& V,
                                      const Eigen::Ref<const MatX3i>& F) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(12 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                  V.row(F(f, 2)).transpose()};
    const double dbl_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (!(dbl_area > 0.0)) continue;
    for (int k = 0; k < 3; ++k) {
      // Angle at corner k is opposite the edge (i, j); cot = (a·b) / |a × b| = (a·b) / (2 area).
      const int i = F(f, (k + 1) % 3);
      const int j = F(f, (k + 2) % 3);
      const Eigen::Vector3d a = p[(k + 1) % 3] - p[k];
      const Eigen::Vector3d b = p[(k + 2) % 3] - p[k];
      const double w = 0.5 * a.dot(b) / dbl_area;
      triplets.emplace_back(i, j, -w);
      triplets.emplace_back(j, i, -w);
      triplets.emplace_back(i, i, w);
      triplets.emplace_back(j, j, w);
    }
  }
  Eigen::SparseMatrix<double> L(V.rows(), V.rows());
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

}  // namespace gg
