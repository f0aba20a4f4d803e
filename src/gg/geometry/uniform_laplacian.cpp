#include "gg/geometry/uniform_laplacian.h"

#include <vector>

namespace gg {

Eigen::SparseMatrix<double> uniform_laplacian(const Eigen::Ref<const MatX3d>& V,
                                              const Eigen::Ref<const MatX3i>& F) {
  const Eigen::Index nv = V.rows();
  // Adjacency with duplicates summed, then every stored off-diagonal entry reset to 1 so that an
  // edge shared by two faces counts once.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(6 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3);
      if (i == j) continue;
      triplets.emplace_back(i, j, 1.0);
      triplets.emplace_back(j, i, 1.0);
    }
  Eigen::SparseMatrix<double> adj(nv, nv);
  adj.setFromTriplets(triplets.begin(), triplets.end());
  for (int k = 0; k < adj.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(adj, k); it; ++it) it.valueRef() = 1.0;

  std::vector<Eigen::Triplet<double>> lt;
  lt.reserve(static_cast<std::size_t>(adj.nonZeros() + nv));
  Eigen::VectorXd degree = Eigen::VectorXd::Zero(nv);
  for (int k = 0; k < adj.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(adj, k); it; ++it) {
      lt.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), -1.0);
      degree(it.col()) += 1.0;
    }
  for (Eigen::Index i = 0; i < nv; ++i)
    if (degree(i) > 0.0) lt.emplace_back(static_cast<int>(i), static_cast<int>(i), degree(i));
  Eigen::SparseMatrix<double> L(nv, nv);
  L.setFromTriplets(lt.begin(), lt.end());
  return L;
}

}  // namespace gg
