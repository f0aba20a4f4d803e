// Neural-Jacobian-Fields style deformation: vertex positions are recovered from one 3×3 matrix
// per face by a Poisson solve, L Phi = Gᵀ A J. The expensive part (operators, pin choice,
// Cholesky factorisation of the reduced Laplacian) happens once in the constructor; solve() and
// backward() are two back-substitutions with that factor, cheap enough to run every iteration.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Which sparse Cholesky factors the reduced Laplacian.
enum class PoissonBackend {
  kAuto,               // CHOLMOD simplicial LLᵀ, the fastest for one 3-column back-substitution
                       // with the reference BLAS (bench/poisson.cpp), falling back to Eigen's
                       // SimplicialLDLT (with a warning) if CHOLMOD fails
  kCholmodSupernodal,  // CHOLMOD supernodal LLᵀ (dense BLAS blocks: pays off with a tuned BLAS)
  kCholmodSimplicial,  // CHOLMOD simplicial LLᵀ
  kSimplicialLDLT,     // Eigen::SimplicialLDLT (no CHOLMOD)
};

struct JacobianDeformerOptions {
  PoissonBackend backend = PoissonBackend::kAuto;
};

// Conventions
// - J is a 3#F by 3 matrix; rows 3f..3f+2 are the 3×3 block of face f in the layout of gg::grad:
//   column c of the block is the target gradient of output coordinate c on face f, i.e. the
//   TRANSPOSE of the deformation Jacobian dPhi/dx. The identity block means "as in the template".
//   A linear map x -> M x is reproduced exactly by the blocks Mᵀ (normal components of a block are
//   ignored by the solve, since Gᵀ annihilates fields normal to their face).
// - Pins: for each face-connected component the pinned vertex is the one closest to the mean of
//   that component's vertex positions (ties: lowest index), so that a rotation or scaling of the
//   whole piece happens about its middle. A pinned vertex always lands at V0 + t; vertices that
//   no face references are pinned as well and likewise land at V0 + t.
// - solve() minimises Σ_f area_f ‖(G Phi)_f - J_f‖² over the free vertices with the pins fixed,
//   then adds the global translation t to every vertex.
class JacobianDeformer {
 public:
  // V0: #V by 3 template positions; F: #F by 3 triangles indexing V0 (validated: at least one
  // face, indices in range, finite coordinates -> InvalidInputError). Throws SolverError if the
  // reduced Laplacian cannot be factored (e.g. a component made only of zero-area faces).
  JacobianDeformer(const MatX3d& V0, const MatX3i& F, const JacobianDeformerOptions& options = {});
  ~JacobianDeformer();
  JacobianDeformer(JacobianDeformer&&) noexcept;
  JacobianDeformer& operator=(JacobianDeformer&&) noexcept;
  JacobianDeformer(const JacobianDeformer&) = delete;
  JacobianDeformer& operator=(const JacobianDeformer&) = delete;

  int num_faces() const { return static_cast<int>(F_.rows()); }
  int num_vertices() const { return static_cast<int>(V0_.rows()); }
  int num_components() const { return static_cast<int>(component_pins_.size()); }

  // 3#F by 3 stack of identity blocks: solve(identity_jacobians(), 0) == V0 (to ~1e-10).
  Eigen::MatrixXd identity_jacobians() const;

  // Vertices from Jacobians (J: 3#F by 3, t: translation). One sparse product and one
  // 3-column back-substitution with the factor computed in the constructor.
  MatX3d solve(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::RowVector3d& t) const;

  // Backward of solve(): given dE/dV (#V by 3) returns dE/dJ (3#F by 3), and dE/dt (the column
  // sums of dE/dV) through dE_dt when it is not null. One back-substitution (L is symmetric).
  Eigen::MatrixXd backward(const Eigen::Ref<const MatX3d>& dE_dV, Eigen::RowVector3d* dE_dt) const;

  // "cholmod" or "simplicial_ldlt": the factorisation actually in use (after any fallback).
  std::string solver_name() const;
  PoissonBackend backend() const { return backend_; }

  // Pinned vertex of each face-connected component (index into V0), in component order
  // (components ordered by their lowest face index).
  const std::vector<int>& component_pins() const { return component_pins_; }
  // True for every vertex that solve() keeps at V0 + t (component pins and unreferenced vertices).
  const std::vector<bool>& is_pinned() const { return pinned_; }

  const MatX3d& template_vertices() const { return V0_; }
  const MatX3i& faces() const { return F_; }
  // Per-face operators on the template: G (3#F by #V, face-major) and face areas (#F).
  const Eigen::SparseMatrix<double>& gradient_operator() const { return G_; }
  const Eigen::VectorXd& areas() const { return areas_; }

 private:
  struct Factor;  // the sparse Cholesky (CHOLMOD or Eigen), kept out of this header

  MatX3d V0_;
  MatX3i F_;
  Eigen::SparseMatrix<double> G_;
  Eigen::VectorXd areas_;
  std::vector<int> component_pins_;
  std::vector<bool> pinned_;
  std::vector<int> free_vertices_;  // free index -> vertex
  // Rows of B = Gᵀ A restricted to the free vertices (#free by 3#F) and its transpose, both
  // row-major so that B_free J and B_freeᵀ Y are gathers.
  Eigen::SparseMatrix<double, Eigen::RowMajor> B_free_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> Bt_free_;
  // Constant part of the right-hand side from the pinned vertices: L_free,pinned V0_pinned.
  Eigen::MatrixXd pinned_rhs_;
  std::unique_ptr<Factor> factor_;
  PoissonBackend backend_ = PoissonBackend::kAuto;
};

}  // namespace gg
