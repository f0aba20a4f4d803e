#include "gg/geometry/grad.h"

#include <Eigen/Geometry>

#include <vector>

namespace gg {

Eigen::SparseMatrix<double> grad(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  const Eigen::Index nf = F.rows();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(9 * nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                  V.row(F(f, 2)).transpose()};
    // N = 2 area * n, so N × e / |N|² = n × e / (2 area).
    const Eigen::Vector3d N = (p[1] - p[0]).cross(p[2] - p[0]);
    const double n2 = N.squaredNorm();
    if (!(n2 > 0.0)) continue;  // degenerate face: zero gradient rows
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = p[(k + 2) % 3] - p[(k + 1) % 3];
      const Eigen::Vector3d g = N.cross(e) / n2;
      for (int d = 0; d < 3; ++d)
        triplets.emplace_back(static_cast<int>(3 * f + d), F(f, k), g(d));
    }
  }
  Eigen::SparseMatrix<double> G(3 * nf, V.rows());
  G.setFromTriplets(triplets.begin(), triplets.end());
  return G;
}

}  // namespace gg
