#include "gg/deform/jacobian_deformer.h"

#include "gg/mesh/connectivity.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <limits>
#include <numeric>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/geometry/face_areas.h"
#include "gg/geometry/grad.h"

namespace gg {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

void validate_template(const MatX3d& V0, const MatX3i& F) {
  if (F.rows() == 0) throw InvalidInputError("JacobianDeformer: the template has no faces");
  if (!V0.allFinite())
    throw InvalidInputError("JacobianDeformer: the template has non-finite vertex coordinates");
  const int nv = static_cast<int>(V0.rows());
  Eigen::Index bad = 0;
  int first_bad = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= nv) {
        if (bad++ == 0) first_bad = F(f, k);
      }
  if (bad > 0)
    throw InvalidInputError("JacobianDeformer: " + std::to_string(bad) +
                            " face corners reference missing vertices (first: vertex " +
                            std::to_string(first_bad) + ", but the template has " +
                            std::to_string(nv) + " vertices)");
}

// out = A X for a row-major sparse A and a dense n by 3 X: a plain gather per output row, about
// 2.5 times faster than Eigen's generic sparse-dense product for three columns (bench/poisson.cpp).
void multiply_3(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& out) {
  out.resize(A.rows(), 3);
  const double* x0 = X.col(0).data();
  const double* x1 = X.col(1).data();
  const double* x2 = X.col(2).data();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int k = outer[r]; k < outer[r + 1]; ++k) {
      const int c = inner[k];
      s0 += val[k] * x0[c];
      s1 += val[k] * x1[c];
      s2 += val[k] * x2[c];
    }
    out(r, 0) = s0;
    out(r, 1) = s1;
    out(r, 2) = s2;
  }
}

}  // namespace

struct JacobianDeformer::Factor {
  std::unique_ptr<Eigen::CholmodDecomposition<SpMat, Eigen::Lower>> cholmod;
  std::unique_ptr<Eigen::SimplicialLDLT<SpMat, Eigen::Lower>> ldlt;

  // Tries CHOLMOD in the given mode; false (and nothing kept) if it fails.
  bool try_cholmod(const SpMat& A, Eigen::CholmodMode mode) {
    auto solver = std::make_unique<Eigen::CholmodDecomposition<SpMat, Eigen::Lower>>();
    solver->cholmod().print = 0;  // failures are reported by us, not printed by CHOLMOD
    solver->setMode(mode);
    // Nested dissection (METIS) gives ~20% less fill than AMD on surface meshes, hence faster
    // back-substitutions; CHOLMOD keeps whichever of the two orderings fills less.
    solver->cholmod().nmethods = 2;
    solver->cholmod().method[0].ordering = CHOLMOD_METIS;
    solver->cholmod().method[1].ordering = CHOLMOD_AMD;
    solver->cholmod().postorder = 1;
    solver->compute(A);
    if (solver->info() != Eigen::Success) return false;
    cholmod = std::move(solver);
    return true;
  }

  bool try_ldlt(const SpMat& A) {
    auto solver = std::make_unique<Eigen::SimplicialLDLT<SpMat, Eigen::Lower>>(A);
    // A PSD-but-singular matrix can factor "successfully" with a zero pivot: reject it.
    if (solver->info() != Eigen::Success || !(solver->vectorD().minCoeff() > 0.0)) return false;
    ldlt = std::move(solver);
    return true;
  }

  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const {
    Eigen::MatrixXd x = cholmod ? Eigen::MatrixXd(cholmod->solve(b)) : Eigen::MatrixXd(ldlt->solve(b));
    return x;
  }
};

JacobianDeformer::JacobianDeformer(const MatX3d& V0, const MatX3i& F,
                                   const JacobianDeformerOptions& options)
    : V0_(V0), F_(F) {
  validate_template(V0_, F_);
  const int nv = num_vertices();

  G_ = grad(V0_, F_);
  areas_ = face_areas(V0_, F_);
  const Eigen::VectorXd area3 = areas_.replicate(1, 3).transpose().reshaped();  // a0 a0 a0 a1 ...
  const SpMat B = (area3.asDiagonal() * G_).transpose();                         // Gᵀ A, #V by 3#F
  const SpMat L = B * G_;                                                        // Gᵀ A G

  // One pin per piece that the Laplacian couples: faces connected through shared vertices.
  const Components pieces = build_connectivity(F_, nv).vertex_components;
  const int num_comp = pieces.count;
  std::vector<bool> referenced(nv, false);
  for (int i = 0; i < nv; ++i) referenced[i] = pieces.vertex_component(i) >= 0;
  std::vector<int> comp(nv, -1);
  std::vector<Eigen::RowVector3d> centroid(num_comp, Eigen::RowVector3d::Zero());
  std::vector<int> count(num_comp, 0);
  for (int i = 0; i < nv; ++i) {
    if (!referenced[i]) continue;
    comp[i] = pieces.vertex_component(i);
    centroid[comp[i]] += V0_.row(i);
    ++count[comp[i]];
  }
  component_pins_.assign(num_comp, -1);
  std::vector<double> best(num_comp, std::numeric_limits<double>::infinity());
  for (int i = 0; i < nv; ++i) {
    if (comp[i] < 0) continue;
    const double d = (V0_.row(i) - centroid[comp[i]] / count[comp[i]]).squaredNorm();
    if (d < best[comp[i]]) {  // strict: ties keep the lowest index
      best[comp[i]] = d;
      component_pins_[comp[i]] = i;
    }
  }
  pinned_.assign(nv, false);
  for (int i = 0; i < nv; ++i) pinned_[i] = !referenced[i];
  for (int p : component_pins_) pinned_[p] = true;

  // Selection of the free rows, and the reduced system.
  std::vector<int> free_index(nv, -1);
  for (int i = 0; i < nv; ++i)
    if (!pinned_[i]) {
      free_index[i] = static_cast<int>(free_vertices_.size());
      free_vertices_.push_back(i);
    }
  const int nfree = static_cast<int>(free_vertices_.size());
  SpMat S(nfree, nv);
  {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(nfree);
    for (int k = 0; k < nfree; ++k) t.emplace_back(k, free_vertices_[k], 1.0);
    S.setFromTriplets(t.begin(), t.end());
  }
  B_free_ = S * B;
  Bt_free_ = SpMat(B_free_.transpose());
  const SpMat SL = S * L;
  const SpMat L_free = SL * S.transpose();
  MatX3d V_pinned = V0_;
  for (int i : free_vertices_) V_pinned.row(i).setZero();
  pinned_rhs_ = SL * V_pinned;

  factor_ = std::make_unique<Factor>();
  if (nfree == 0) {
    backend_ = PoissonBackend::kSimplicialLDLT;
    return;  // nothing to solve: every face repeats one vertex index
  }
  const PoissonBackend want = options.backend;
  bool ok = false;
  if (want == PoissonBackend::kAuto || want == PoissonBackend::kCholmodSimplicial) {
    ok = factor_->try_cholmod(L_free, Eigen::CholmodSimplicialLLt);
    backend_ = PoissonBackend::kCholmodSimplicial;
  } else if (want == PoissonBackend::kCholmodSupernodal) {
    ok = factor_->try_cholmod(L_free, Eigen::CholmodSupernodalLLt);
    backend_ = PoissonBackend::kCholmodSupernodal;
  }
  if (!ok && want != PoissonBackend::kSimplicialLDLT)
    warn("JacobianDeformer: CHOLMOD could not factor the template's Laplacian ({} unknowns); "
         "falling back to Eigen's SimplicialLDLT",
         nfree);
  if (!ok) {
    ok = factor_->try_ldlt(L_free);
    backend_ = PoissonBackend::kSimplicialLDLT;
  }
  if (!ok)
    throw SolverError(
        "JacobianDeformer: the template's Laplacian cannot be factored (is a connected piece made "
        "only of zero-area triangles?); clean degenerate faces first");
}

JacobianDeformer::~JacobianDeformer() = default;
JacobianDeformer::JacobianDeformer(JacobianDeformer&&) noexcept = default;
JacobianDeformer& JacobianDeformer::operator=(JacobianDeformer&&) noexcept = default;

Eigen::MatrixXd JacobianDeformer::identity_jacobians() const {
  Eigen::MatrixXd J(3 * num_faces(), 3);
  for (int f = 0; f < num_faces(); ++f) J.block<3, 3>(3 * f, 0).setIdentity();
  return J;
}

MatX3d JacobianDeformer::solve(const Eigen::Ref<const Eigen::MatrixXd>& J,
                               const Eigen::RowVector3d& t) const {
  if (J.rows() != 3 * num_faces() || J.cols() != 3)
    throw InvalidInputError("JacobianDeformer::solve: J must be " + std::to_string(3 * num_faces()) +
                            " by 3 (three rows per face), got " + std::to_string(J.rows()) + " by " +
                            std::to_string(J.cols()));
  MatX3d V = V0_;
  if (!free_vertices_.empty()) {
    Eigen::MatrixXd rhs;
    multiply_3(B_free_, J, rhs);
    rhs -= pinned_rhs_;
    const Eigen::MatrixXd X = factor_->solve(rhs);
    for (std::size_t k = 0; k < free_vertices_.size(); ++k) V.row(free_vertices_[k]) = X.row(k);
  }
  V.rowwise() += t;
  return V;
}

Eigen::MatrixXd JacobianDeformer::backward(const Eigen::Ref<const MatX3d>& dE_dV,
                                           Eigen::RowVector3d* dE_dt) const {
  if (dE_dV.rows() != num_vertices())
    throw InvalidInputError("JacobianDeformer::backward: dE/dV must be " +
                            std::to_string(num_vertices()) + " by 3, got " +
                            std::to_string(dE_dV.rows()) + " rows");
  if (dE_dt) *dE_dt = dE_dV.colwise().sum();
  if (free_vertices_.empty()) return Eigen::MatrixXd::Zero(3 * num_faces(), 3);
  Eigen::MatrixXd g(free_vertices_.size(), 3);
  for (std::size_t k = 0; k < free_vertices_.size(); ++k) g.row(k) = dE_dV.row(free_vertices_[k]);
  const Eigen::MatrixXd y = factor_->solve(g);
  Eigen::MatrixXd dE_dJ;
  multiply_3(Bt_free_, y, dE_dJ);
  return dE_dJ;
}

std::string JacobianDeformer::solver_name() const {
  return factor_ && factor_->cholmod ? "cholmod" : "simplicial_ldlt";
}

}  // namespace gg
