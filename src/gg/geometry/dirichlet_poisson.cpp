#include "gg/geometry/dirichlet_poisson.h"

#include <Eigen/SparseCholesky>

#include "gg/core/errors.h"
#include "gg/geometry/cotmatrix.h"
#include "gg/geometry/massmatrix.h"

namespace gg {

Eigen::VectorXd solve_dirichlet_poisson(const Eigen::Ref<const MatX3d>& V,
                                        const Eigen::Ref<const MatX3i>& F,
                                        const std::vector<bool>& fixed,
                                        const Eigen::Ref<const Eigen::VectorXd>& f) {
  const int nv = static_cast<int>(V.rows());
  if (static_cast<int>(fixed.size()) != nv || f.size() != nv) {
    throw InvalidInputError("dirichlet_poisson: fixed flags and right-hand side need one value per vertex");
  }
  const Eigen::SparseMatrix<double> K = cotmatrix(V, F);
  const Eigen::SparseMatrix<double> M = massmatrix(V, F, MassMatrixType::kVoronoi);
  std::vector<int> free_index(static_cast<std::size_t>(nv), -1);
  int n_free = 0;
  for (int v = 0; v < nv; ++v) {
    if (!fixed[static_cast<std::size_t>(v)]) free_index[static_cast<std::size_t>(v)] = n_free++;
  }
  if (n_free == 0) throw InvalidInputError("dirichlet_poisson: every vertex is fixed");
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(K.nonZeros()));
  for (int c = 0; c < K.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, c); it; ++it) {
      const int r = free_index[static_cast<std::size_t>(it.row())];
      const int q = free_index[static_cast<std::size_t>(it.col())];
      if (r >= 0 && q >= 0) trip.emplace_back(r, q, it.value());
    }
  }
  Eigen::SparseMatrix<double> Kff(n_free, n_free);
  Kff.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd rhs(n_free);
  const Eigen::VectorXd mdiag = M.diagonal();
  for (int v = 0; v < nv; ++v) {
    const int i = free_index[static_cast<std::size_t>(v)];
    if (i >= 0) rhs(i) = mdiag(v) * f(v);
  }
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(Kff);
  if (llt.info() != Eigen::Success) {
    throw SolverError("dirichlet_poisson: the Poisson matrix is not positive definite");
  }
  const Eigen::VectorXd hf = llt.solve(rhs);
  if (llt.info() != Eigen::Success || !hf.allFinite()) {
    throw SolverError("dirichlet_poisson: the Poisson solve failed");
  }
  Eigen::VectorXd h = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v) {
    const int i = free_index[static_cast<std::size_t>(v)];
    if (i >= 0) h(v) = hf(i);
  }
  return h;
}

}  // namespace gg
