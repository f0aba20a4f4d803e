#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "gg/core/errors.h"
#include "gg/core/rng.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/mesh/primitives.h"

namespace {

using gg::JacobianDeformer;
using gg::MatX3d;
using gg::MatX3i;
using gg::PoissonBackend;

struct Mesh {
  MatX3d V;
  MatX3i F;
};

Mesh from(const gg::TriMesh& m) { return {m.V, m.F}; }

// Pieces side by side in one vertex/face buffer.
Mesh concat(const std::vector<Mesh>& parts) {
  Mesh out;
  Eigen::Index nv = 0, nf = 0;
  for (const Mesh& p : parts) nv += p.V.rows(), nf += p.F.rows();
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  nv = nf = 0;
  for (const Mesh& p : parts) {
    out.V.middleRows(nv, p.V.rows()) = p.V;
    out.F.middleRows(nf, p.F.rows()) = p.F.array() + static_cast<int>(nv);
    nv += p.V.rows();
    nf += p.F.rows();
  }
  return out;
}

Mesh translated(Mesh m, const Eigen::RowVector3d& d) {
  m.V.rowwise() += d;
  return m;
}

// Two spheres and a grid: three face-connected components.
Mesh three_pieces() {
  return concat({translated(from(gg::make_icosphere(1.0, 2)), {-3, 0, 0}),
                 translated(from(gg::make_icosphere(0.5, 1)), {3, 1, 0}),
                 translated(from(gg::make_grid(2.0, 1.0, 6, 3)), {0, -3, 0.5})});
}

Eigen::MatrixXd blocks(int nf, const Eigen::Matrix3d& B) { return B.replicate(nf, 1); }

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

// Pin of the component that contains vertex i (components found through the pins' positions in
// the test meshes: each piece is a contiguous vertex range).
int pin_of(const JacobianDeformer& d, const std::vector<std::pair<int, int>>& ranges, int i) {
  for (std::size_t c = 0; c < ranges.size(); ++c)
    if (i >= ranges[c].first && i < ranges[c].second) {
      for (int p : d.component_pins())
        if (p >= ranges[c].first && p < ranges[c].second) return p;
    }
  return -1;
}

const PoissonBackend kBackends[] = {PoissonBackend::kAuto, PoissonBackend::kCholmodSupernodal,
                                    PoissonBackend::kCholmodSimplicial,
                                    PoissonBackend::kSimplicialLDLT};

}  // namespace

TEST(JacobianDeformer, IdentityReproducesTemplate) {
  const std::vector<Mesh> meshes = {from(gg::make_grid(2.0, 1.0, 12, 7)),
                                    from(gg::make_tube(0.5, 2.0, 16, 6)),
                                    from(gg::make_icosphere(1.0, 3)), three_pieces()};
  for (PoissonBackend b : kBackends) {
    for (const Mesh& m : meshes) {
      const JacobianDeformer d(m.V, m.F, {b});
      EXPECT_EQ(d.solver_name(), b == PoissonBackend::kSimplicialLDLT ? "simplicial_ldlt" : "cholmod");
      EXPECT_EQ(d.backend(), b == PoissonBackend::kAuto ? PoissonBackend::kCholmodSimplicial : b);
      const Eigen::MatrixXd J = d.identity_jacobians();
      ASSERT_EQ(J.rows(), 3 * m.F.rows());
      ASSERT_EQ(J.cols(), 3);
      const MatX3d V = d.solve(J, Eigen::RowVector3d::Zero());
      EXPECT_LT(max_abs(V - m.V), 1e-10);
      const Eigen::RowVector3d t(0.3, -1.0, 2.0);
      const MatX3d Vt = d.solve(J, t);
      EXPECT_LT(max_abs(Vt.rowwise() - t - m.V), 1e-10);
    }
  }
}

TEST(JacobianDeformer, UniformScalingScalesAboutThePin) {
  const Mesh m = from(gg::make_icosphere(1.0, 3));
  const JacobianDeformer d(m.V, m.F);
  ASSERT_EQ(d.num_components(), 1);
  const int p = d.component_pins()[0];
  const double s = 1.7;
  const MatX3d V = d.solve(blocks(d.num_faces(), s * Eigen::Matrix3d::Identity()), Eigen::RowVector3d::Zero());
  MatX3d expected = s * (m.V.rowwise() - m.V.row(p));
  expected.rowwise() += m.V.row(p);
  EXPECT_LT(max_abs(V - expected), 1e-10);
}

TEST(JacobianDeformer, PinIsTheVertexClosestToTheCentroid) {
  Mesh m = from(gg::make_grid(2.0, 1.0, 6, 4));
  m.V.rowwise() += Eigen::RowVector3d(5, 5, 0);
  const JacobianDeformer d(m.V, m.F);
  const Eigen::RowVector3d c = m.V.colwise().mean();
  Eigen::Index best;
  (m.V.rowwise() - c).rowwise().squaredNorm().minCoeff(&best);
  EXPECT_EQ(d.component_pins()[0], static_cast<int>(best));
}

TEST(JacobianDeformer, LinearJacobiansGiveThatLinearMap) {
  const Mesh m = from(gg::make_tube(0.6, 1.5, 20, 8));
  const JacobianDeformer d(m.V, m.F);
  const int p = d.component_pins()[0];
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Eigen::Matrix3d M;  // a general (sheared, anisotropic) linear map
  M << 1.2, 0.3, 0, -0.2, 0.8, 0.1, 0.05, 0, 1.5;
  for (const Eigen::Matrix3d& A : {Eigen::Matrix3d(R), M}) {
    // Blocks are the transpose of dPhi/dx: x -> A x needs Aᵀ.
    const Eigen::RowVector3d t(0.1, 0.2, -0.3);
    const MatX3d V = d.solve(blocks(d.num_faces(), A.transpose()), t);
    MatX3d expected = (m.V.rowwise() - m.V.row(p)) * A.transpose();
    expected.rowwise() += m.V.row(p) + t;
    EXPECT_LT(max_abs(V - expected), 1e-10);
  }
  // The rotation keeps edge lengths.
  const MatX3d V = d.solve(blocks(d.num_faces(), R.transpose()), Eigen::RowVector3d::Zero());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    EXPECT_NEAR((V.row(m.F(f, 0)) - V.row(m.F(f, 1))).norm(),
                (m.V.row(m.F(f, 0)) - m.V.row(m.F(f, 1))).norm(), 1e-10);
}

TEST(JacobianDeformer, SolveIsTheLeastSquaresMinimiser) {
  // For non-integrable J the solution minimises Σ area ‖G V - J‖²: the gradient Gᵀ A (G V - J)
  // vanishes at every free vertex.
  const Mesh m = three_pieces();
  const JacobianDeformer d(m.V, m.F);
  gg::Rng rng(17);
  Eigen::MatrixXd J = d.identity_jacobians();
  for (Eigen::Index i = 0; i < J.size(); ++i) J.data()[i] += 0.3 * rng.normal();
  const MatX3d V = d.solve(J, Eigen::RowVector3d::Zero());
  const Eigen::VectorXd a3 = d.areas().replicate(1, 3).transpose().reshaped();
  const Eigen::MatrixXd r =
      d.gradient_operator().transpose() * (a3.asDiagonal() * (d.gradient_operator() * V - J));
  double scale = (d.gradient_operator().transpose() * (a3.asDiagonal() * J)).cwiseAbs().maxCoeff();
  for (int i = 0; i < d.num_vertices(); ++i) {
    if (d.is_pinned()[i]) {
      EXPECT_LT((V.row(i) - m.V.row(i)).norm(), 1e-14);
    } else {
      EXPECT_LT(r.row(i).cwiseAbs().maxCoeff(), 1e-10 * scale) << "vertex " << i;
    }
  }
}

TEST(JacobianDeformer, BackwardMatchesFiniteDifferences) {
  for (PoissonBackend b : kBackends) {
    for (const Mesh& m : {from(gg::make_icosphere(1.0, 2)), three_pieces()}) {
      const JacobianDeformer d(m.V, m.F, {b});
      gg::Rng rng(42);
      auto randn = [&](Eigen::Index r, Eigen::Index c) {
        Eigen::MatrixXd X(r, c);
        for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = rng.normal();
        return X;
      };
      const MatX3d W = randn(d.num_vertices(), 3);
      const Eigen::MatrixXd J = d.identity_jacobians() + 0.2 * randn(3 * d.num_faces(), 3);
      const Eigen::RowVector3d t = randn(1, 3);
      auto energy = [&](const Eigen::MatrixXd& Jx, const Eigen::RowVector3d& tx) {
        const MatX3d V = d.solve(Jx, tx);
        return (W.array() * V.array()).sum() + 0.5 * V.squaredNorm();
      };
      const MatX3d V = d.solve(J, t);
      Eigen::RowVector3d dE_dt;
      const Eigen::MatrixXd dE_dJ = d.backward(W + V, &dE_dt);
      ASSERT_EQ(dE_dJ.rows(), 3 * d.num_faces());
      ASSERT_EQ(dE_dJ.cols(), 3);
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::MatrixXd dJ = randn(3 * d.num_faces(), 3);
        const Eigen::RowVector3d dt = randn(1, 3);
        const double h = 1e-4;
        const double fd = (energy(J + h * dJ, t + h * dt) - energy(J - h * dJ, t - h * dt)) / (2 * h);
        const double analytic = (dE_dJ.array() * dJ.array()).sum() + dE_dt.dot(dt);
        EXPECT_LT(std::abs(fd - analytic), 1e-6 * std::abs(analytic)) << fd << " vs " << analytic;
        // Each part separately, so that an error in dE/dt cannot hide one in dE/dJ.
        const double fd_j = (energy(J + h * dJ, t) - energy(J - h * dJ, t)) / (2 * h);
        EXPECT_LT(std::abs(fd_j - (dE_dJ.array() * dJ.array()).sum()), 1e-6 * std::abs(fd_j));
        const double fd_t = (energy(J, t + h * dt) - energy(J, t - h * dt)) / (2 * h);
        EXPECT_LT(std::abs(fd_t - dE_dt.dot(dt)), 1e-6 * std::abs(fd_t));
      }
    }
  }
}

TEST(JacobianDeformer, EachPieceKeepsItsPinAndDeformsIndependently) {
  const Mesh m = three_pieces();
  const int n0 = 162, n1 = 42;  // icosphere levels 2 and 1
  const std::vector<std::pair<int, int>> ranges = {
      {0, n0}, {n0, n0 + n1}, {n0 + n1, static_cast<int>(m.V.rows())}};
  const JacobianDeformer d(m.V, m.F);
  ASSERT_EQ(d.num_components(), 3);
  for (std::size_t c = 0; c < ranges.size(); ++c) {
    const int p = d.component_pins()[c];
    EXPECT_GE(p, ranges[c].first);  // one pin per piece, in face order
    EXPECT_LT(p, ranges[c].second);
  }
  // Piece 0 scaled by 2, piece 1 rotated, piece 2 unchanged.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::MatrixXd J = d.identity_jacobians();
  const int f0 = 320, f1 = 80;  // faces of the two spheres
  for (int f = 0; f < f0; ++f) J.block<3, 3>(3 * f, 0) = 2.0 * Eigen::Matrix3d::Identity();
  for (int f = f0; f < f0 + f1; ++f) J.block<3, 3>(3 * f, 0) = R.transpose();
  const Eigen::RowVector3d t(1, 2, 3);
  const MatX3d V = d.solve(J, t);
  for (int i = 0; i < d.num_vertices(); ++i) {
    const int p = pin_of(d, ranges, i);
    Eigen::RowVector3d e = m.V.row(i) - m.V.row(p);
    if (i < n0) e *= 2.0;
    else if (i < n0 + n1) e = e * R.transpose();
    EXPECT_LT((V.row(i) - (m.V.row(p) + e + t)).norm(), 1e-10) << "vertex " << i;
  }
  for (int p : d.component_pins()) EXPECT_LT((V.row(p) - m.V.row(p) - t).norm(), 1e-14);
}

TEST(JacobianDeformer, UnreferencedVertexIsPinnedAndHarmless) {
  const Mesh g = from(gg::make_grid(1.0, 1.0, 5, 5));
  Mesh m;
  m.V.resize(g.V.rows() + 2, 3);
  m.V << Eigen::RowVector3d(9, 9, 9), g.V, Eigen::RowVector3d(-9, 0, 0);
  m.F = g.F.array() + 1;
  for (PoissonBackend b : kBackends) {
    const JacobianDeformer d(m.V, m.F, {b});
    EXPECT_EQ(d.num_components(), 1);
    EXPECT_TRUE(d.is_pinned()[0]);
    EXPECT_TRUE(d.is_pinned()[m.V.rows() - 1]);
    const Eigen::RowVector3d t(0.5, 0, 0);
    MatX3d V = d.solve(d.identity_jacobians(), t);
    EXPECT_LT(max_abs(V.rowwise() - t - m.V), 1e-10);
    V = d.solve(blocks(d.num_faces(), 3.0 * Eigen::Matrix3d::Identity()), t);
    EXPECT_LT((V.row(0) - m.V.row(0) - t).norm(), 1e-15);
    // Gradients w.r.t. unreferenced vertices reach only t.
    MatX3d g_unref = MatX3d::Zero(m.V.rows(), 3);
    g_unref.row(0) << 1, 2, 3;
    Eigen::RowVector3d dt;
    EXPECT_EQ(max_abs(d.backward(g_unref, &dt)), 0.0);
    EXPECT_EQ(dt, Eigen::RowVector3d(1, 2, 3));
  }
}

TEST(JacobianDeformer, RejectsBadInput) {
  const Mesh m = from(gg::make_grid(1.0, 1.0, 2, 2));
  MatX3i bad = m.F;
  bad(3, 1) = 100;
  EXPECT_THROW(JacobianDeformer(m.V, bad), gg::InvalidInputError);
  EXPECT_THROW(JacobianDeformer(m.V, MatX3i(0, 3)), gg::InvalidInputError);
  MatX3d nan = m.V;
  nan(2, 2) = std::nan("");
  EXPECT_THROW(JacobianDeformer(nan, m.F), gg::InvalidInputError);
  const JacobianDeformer d(m.V, m.F);
  EXPECT_THROW(d.solve(Eigen::MatrixXd::Zero(3 * d.num_faces() - 3, 3), Eigen::RowVector3d::Zero()),
               gg::InvalidInputError);
  EXPECT_THROW(d.backward(MatX3d::Zero(2, 3), nullptr), gg::InvalidInputError);
}

TEST(JacobianDeformer, ComponentOfOnlyDegenerateFacesIsASolverError) {
  Mesh m = from(gg::make_grid(1.0, 1.0, 2, 2));
  const Eigen::Index n = m.V.rows();
  m.V.conservativeResize(n + 3, 3);
  m.V.bottomRows(3) << 5, 0, 0, 6, 0, 0, 7, 0, 0;  // a collinear triangle on its own
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.bottomRows(1) << n, n + 1, n + 2;
  for (PoissonBackend b : kBackends) EXPECT_THROW(JacobianDeformer(m.V, m.F, {b}), gg::SolverError);
}
