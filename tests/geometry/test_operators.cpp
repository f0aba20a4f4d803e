#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "gg/core/rng.h"
#include "gg/geometry/cotmatrix.h"
#include "gg/geometry/face_areas.h"
#include "gg/geometry/face_normals.h"
#include "gg/geometry/grad.h"
#include "gg/geometry/massmatrix.h"
#include "gg/geometry/uniform_laplacian.h"
#include "gg/mesh/primitives.h"

namespace {

using gg::MatX3d;
using gg::MatX3i;
using SpMat = Eigen::SparseMatrix<double>;

// An icosphere with every vertex moved randomly: irregular, curved, some obtuse triangles.
gg::TriMesh random_sphere(std::uint64_t seed, int levels = 2) {
  gg::TriMesh m = gg::make_icosphere(1.0, levels);
  gg::Rng rng(seed);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int d = 0; d < 3; ++d) m.V(i, d) += rng.uniform(-0.08, 0.08);
  return m;
}

// A grid in the XY plane with jittered interior vertices, then rigidly moved to a random pose.
gg::TriMesh random_planar(std::uint64_t seed, Eigen::Vector3d* normal) {
  gg::TriMesh m = gg::make_grid(2.0, 1.5, 8, 6);
  gg::Rng rng(seed);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    m.V(i, 0) += rng.uniform(-0.06, 0.06);
    m.V(i, 1) += rng.uniform(-0.06, 0.06);
  }
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  m.V = (m.V * R.transpose()).eval();
  *normal = R.col(2);
  return m;
}

Eigen::MatrixXd dense(const SpMat& A) { return Eigen::MatrixXd(A); }

double total_area(const gg::TriMesh& m) { return gg::face_areas(m.V, m.F).sum(); }

}  // namespace

TEST(FaceAreas, GridAreaIsWidthTimesHeight) {
  const gg::TriMesh m = gg::make_grid(3.0, 2.0, 7, 5);
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  ASSERT_EQ(A.size(), m.F.rows());
  EXPECT_NEAR(A.sum(), 6.0, 1e-12);
  EXPECT_NEAR(A.minCoeff(), 6.0 / (7 * 5 * 2), 1e-12);
  EXPECT_NEAR(A.maxCoeff(), 6.0 / (7 * 5 * 2), 1e-12);
}

TEST(FaceAreas, SingleTriangleAndDegenerate) {
  MatX3d V(4, 3);
  V << 0, 0, 0, 2, 0, 0, 0, 3, 0, 4, 0, 0;
  MatX3i F(2, 3);
  F << 0, 1, 2, 0, 1, 3;  // second one is collinear
  const Eigen::VectorXd A = gg::face_areas(V, F);
  EXPECT_DOUBLE_EQ(A(0), 3.0);
  EXPECT_DOUBLE_EQ(A(1), 0.0);
}

TEST(FaceNormals, UnitOutwardAndZeroForDegenerate) {
  const gg::TriMesh s = random_sphere(3);
  const MatX3d N = gg::face_normals(s.V, s.F);
  ASSERT_EQ(N.rows(), s.F.rows());
  for (Eigen::Index f = 0; f < N.rows(); ++f) {
    EXPECT_NEAR(N.row(f).norm(), 1.0, 1e-12);
    const Eigen::RowVector3d c = (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2))) / 3.0;
    EXPECT_GT(N.row(f).dot(c), 0.0) << "face " << f << " points inward";
    // Orthogonal to the face's edges.
    EXPECT_NEAR(N.row(f).dot(s.V.row(s.F(f, 1)) - s.V.row(s.F(f, 0))), 0.0, 1e-12);
    EXPECT_NEAR(N.row(f).dot(s.V.row(s.F(f, 2)) - s.V.row(s.F(f, 0))), 0.0, 1e-12);
  }
  const gg::TriMesh g = gg::make_grid(1, 1, 3, 3);
  const MatX3d NG = gg::face_normals(g.V, g.F);
  for (Eigen::Index f = 0; f < NG.rows(); ++f) EXPECT_NEAR(NG(f, 2), 1.0, 1e-15);

  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 1, 1, 2, 2, 2;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  EXPECT_EQ(gg::face_normals(V, F).row(0).norm(), 0.0);
}

TEST(Grad, ShapeAndFaceMajorStacking) {
  // One right triangle in the XY plane: phi_0 = 1 - x - y, phi_1 = x, phi_2 = y.
  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  const Eigen::MatrixXd G = dense(gg::grad(V, F));
  ASSERT_EQ(G.rows(), 3);
  ASSERT_EQ(G.cols(), 3);
  Eigen::Matrix3d expected;
  expected << -1, 1, 0,  // d/dx of phi_0, phi_1, phi_2
      -1, 0, 1,          // d/dy
      0, 0, 0;           // d/dz
  EXPECT_LT((G - expected).norm(), 1e-15);

  const gg::TriMesh m = random_sphere(1);
  const SpMat Gs = gg::grad(m.V, m.F);
  EXPECT_EQ(Gs.rows(), 3 * m.F.rows());
  EXPECT_EQ(Gs.cols(), m.V.rows());
  EXPECT_EQ(Gs.nonZeros(), 9 * m.F.rows());
}

TEST(Grad, ExactOnLinearFunctionsInThePlane) {
  Eigen::Vector3d n;
  const gg::TriMesh m = random_planar(11, &n);
  const SpMat G = gg::grad(m.V, m.F);
  gg::Rng rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Vector3d a(rng.normal(), rng.normal(), rng.normal());
    const double b = rng.normal();
    const Eigen::VectorXd phi = (m.V * a).array() + b;
    const Eigen::VectorXd g = G * phi;
    const Eigen::Vector3d tangential = a - a.dot(n) * n;  // the in-plane part is all a plane sees
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      EXPECT_LT((g.segment<3>(3 * f) - tangential).norm(), 1e-12) << "face " << f;
  }
}

TEST(Grad, OfPositionsIsTangentProjectorOnCurvedMesh) {
  const gg::TriMesh m = random_sphere(2);
  const Eigen::MatrixXd GV = gg::grad(m.V, m.F) * m.V;
  const MatX3d N = gg::face_normals(m.V, m.F);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d n = N.row(f).transpose();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
    EXPECT_LT((GV.block<3, 3>(3 * f, 0) - P).norm(), 1e-11) << "face " << f;
  }
  // A linear map x -> M x gives the blocks P Mᵀ: column c is the gradient of output coordinate c.
  Eigen::Matrix3d M;
  M << 1, 2, 0, -1, 0.5, 3, 0.25, 0, 2;
  const Eigen::MatrixXd GMV = gg::grad(m.V, m.F) * (m.V * M.transpose());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d n = N.row(f).transpose();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
    EXPECT_LT((GMV.block<3, 3>(3 * f, 0) - P * M.transpose()).norm(), 1e-10);
  }
}

TEST(Grad, MatchesEdgeDifferencesForAnyField) {
  const gg::TriMesh m = random_sphere(4);
  const SpMat G = gg::grad(m.V, m.F);
  const MatX3d N = gg::face_normals(m.V, m.F);
  gg::Rng rng(9);
  Eigen::VectorXd phi(m.V.rows());
  for (Eigen::Index i = 0; i < phi.size(); ++i) phi(i) = rng.normal();
  const Eigen::VectorXd g = G * phi;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::RowVector3d gf = g.segment<3>(3 * f).transpose();
    EXPECT_NEAR(gf.dot(N.row(f)), 0.0, 1e-10);
    for (int k = 0; k < 3; ++k) {
      const int i = m.F(f, k), j = m.F(f, (k + 1) % 3);
      EXPECT_NEAR(gf.dot(m.V.row(j) - m.V.row(i)), phi(j) - phi(i), 1e-10);
    }
  }
}

TEST(Grad, DegenerateFaceHasZeroRows) {
  MatX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0;
  MatX3i F(2, 3);
  F << 0, 1, 2, 0, 1, 3;
  const Eigen::MatrixXd G = dense(gg::grad(V, F));
  EXPECT_TRUE(G.allFinite());
  EXPECT_EQ(G.block(3, 0, 3, 4).norm(), 0.0);
}

TEST(Cotmatrix, EqualsGradTransposeAreaGrad) {
  const gg::TriMesh m = random_sphere(6);
  const SpMat G = gg::grad(m.V, m.F);
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  const Eigen::VectorXd A3 = A.replicate(1, 3).transpose().reshaped();
  const Eigen::MatrixXd GtAG = dense(SpMat(G.transpose() * A3.asDiagonal() * G));
  const Eigen::MatrixXd L = dense(gg::cotmatrix(m.V, m.F));
  EXPECT_LT((L - GtAG).cwiseAbs().maxCoeff(), 1e-12 * L.cwiseAbs().maxCoeff());
}

TEST(Cotmatrix, EqualsClassicCotangentFormula) {
  const gg::TriMesh m = random_sphere(7);
  // Independent construction: angles by acos, cot = 1/tan, per-edge sums over adjacent faces.
  std::map<std::pair<int, int>, double> w;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int o = m.F(f, k), i = m.F(f, (k + 1) % 3), j = m.F(f, (k + 2) % 3);
      const Eigen::RowVector3d a = (m.V.row(i) - m.V.row(o)).normalized();
      const Eigen::RowVector3d b = (m.V.row(j) - m.V.row(o)).normalized();
      const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
      w[{std::min(i, j), std::max(i, j)}] += 0.5 / std::tan(angle);
    }
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(m.V.rows(), m.V.rows());
  for (const auto& [e, we] : w) {
    expected(e.first, e.second) -= we;
    expected(e.second, e.first) -= we;
    expected(e.first, e.first) += we;
    expected(e.second, e.second) += we;
  }
  const Eigen::MatrixXd L = dense(gg::cotmatrix(m.V, m.F));
  EXPECT_LT((L - expected).cwiseAbs().maxCoeff(), 1e-10);
  // Same sparsity: one off-diagonal pair per edge.
  const SpMat Ls = gg::cotmatrix(m.V, m.F);
  EXPECT_EQ(Ls.nonZeros(), static_cast<Eigen::Index>(2 * w.size() + m.V.rows()));
}

TEST(Cotmatrix, EquilateralTriangleWeights) {
  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  const Eigen::MatrixXd L = dense(gg::cotmatrix(V, F));
  const double c = 0.5 / std::sqrt(3.0);  // ½ cot 60°
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(L(i, j), i == j ? 2 * c : -c, 1e-15);
}

TEST(Cotmatrix, RowsSumToZeroSymmetricPositiveSemidefinite) {
  for (std::uint64_t seed : {1u, 2u}) {
    const gg::TriMesh m = random_sphere(seed);
    const SpMat L = gg::cotmatrix(m.V, m.F);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(m.V.rows());
    EXPECT_LT((L * ones).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::MatrixXd D = dense(L);
    EXPECT_EQ((D - D.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D);
    const Eigen::VectorXd ev = eig.eigenvalues();
    EXPECT_GT(ev(0), -1e-12);
    EXPECT_LT(std::abs(ev(0)), 1e-12);  // constants: one zero eigenvalue
    EXPECT_GT(ev(1), 1e-6);             // connected: only one
  }
  // Positive on any non-constant field, by the Dirichlet energy identity xᵀLx = Σ area |grad x|².
  const gg::TriMesh m = random_sphere(3);
  gg::Rng rng(1);
  Eigen::VectorXd x(m.V.rows());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = rng.normal();
  const Eigen::VectorXd g = gg::grad(m.V, m.F) * x;
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  double energy = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) energy += A(f) * g.segment<3>(3 * f).squaredNorm();
  EXPECT_NEAR(x.dot(gg::cotmatrix(m.V, m.F) * x), energy, 1e-10 * energy);
}

TEST(Cotmatrix, InvariantUnderRigidMotion) {
  const gg::TriMesh m = random_sphere(8);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(-0.3, 0.8, 0.5).normalized()).toRotationMatrix();
  MatX3d V2 = m.V * R.transpose();
  V2.rowwise() += Eigen::RowVector3d(3.0, -2.0, 7.5);
  const Eigen::MatrixXd L1 = dense(gg::cotmatrix(m.V, m.F));
  const Eigen::MatrixXd L2 = dense(gg::cotmatrix(V2, m.F));
  EXPECT_LT((L1 - L2).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_LT((gg::face_areas(m.V, m.F) - gg::face_areas(V2, m.F)).cwiseAbs().maxCoeff(), 1e-13);
  // Normals rotate with the mesh.
  const MatX3d N1 = gg::face_normals(m.V, m.F), N2 = gg::face_normals(V2, m.F);
  EXPECT_LT((N1 * R.transpose() - N2).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Massmatrix, SumsToTotalAreaForBothTypes) {
  for (auto type : {gg::MassMatrixType::kBarycentric, gg::MassMatrixType::kVoronoi}) {
    for (const gg::TriMesh& m : {random_sphere(5), gg::make_grid(3, 2, 6, 4), gg::make_tube(1, 2, 12, 5)}) {
      const SpMat M = gg::massmatrix(m.V, m.F, type);
      ASSERT_EQ(M.rows(), m.V.rows());
      EXPECT_EQ(M.nonZeros(), m.V.rows());
      const Eigen::VectorXd d = M.diagonal();
      EXPECT_GT(d.minCoeff(), 0.0);
      EXPECT_NEAR(d.sum(), total_area(m), 1e-12 * total_area(m));
    }
  }
}

TEST(Massmatrix, KnownSplits) {
  // Equilateral: both types give a third each.
  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  const double a = std::sqrt(3.0) / 4;
  for (auto type : {gg::MassMatrixType::kBarycentric, gg::MassMatrixType::kVoronoi}) {
    const Eigen::VectorXd d = gg::massmatrix(V, F, type).diagonal();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d(i), a / 3, 1e-15);
  }
  // Right isoceles triangle (non-obtuse, circumcentre at the hypotenuse midpoint): the right
  // corner gets half the area, the others a quarter each.
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::VectorXd d = gg::massmatrix(V, F, gg::MassMatrixType::kVoronoi).diagonal();
  EXPECT_NEAR(d(0), 0.25, 1e-15);
  EXPECT_NEAR(d(1), 0.125, 1e-15);
  EXPECT_NEAR(d(2), 0.125, 1e-15);
  // Obtuse corner at vertex 2.
  V << 0, 0, 0, 4, 0, 0, 2, 0.5, 0;
  d = gg::massmatrix(V, F, gg::MassMatrixType::kVoronoi).diagonal();
  EXPECT_NEAR(d(2), 0.5, 1e-15);
  EXPECT_NEAR(d(0), 0.25, 1e-15);
  EXPECT_NEAR(d(1), 0.25, 1e-15);
}

TEST(UniformLaplacian, GraphLaplacianOfTheEdges) {
  const gg::TriMesh m = gg::make_grid(1, 1, 4, 3);
  const SpMat L = gg::uniform_laplacian(m.V, m.F);
  const Eigen::MatrixXd D = dense(L);
  std::set<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = m.F(f, k), j = m.F(f, (k + 1) % 3);
      edges.insert({std::min(i, j), std::max(i, j)});
    }
  EXPECT_EQ(L.nonZeros(), static_cast<Eigen::Index>(2 * edges.size() + m.V.rows()));
  EXPECT_EQ(static_cast<Eigen::Index>(edges.size()), m.V.rows() + m.F.rows() - 1);  // Euler, disk
  for (const auto& [i, j] : edges) {
    EXPECT_EQ(D(i, j), -1.0);
    EXPECT_EQ(D(j, i), -1.0);
  }
  EXPECT_LT((L * Eigen::VectorXd::Ones(m.V.rows())).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ((D - D.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // Diagonal = valence (the grid alternates its diagonals: interior vertices have 4 or 8).
  Eigen::VectorXd valence = Eigen::VectorXd::Zero(m.V.rows());
  for (const auto& [i, j] : edges) valence(i) += 1, valence(j) += 1;
  EXPECT_EQ((D.diagonal() - valence).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(D.diagonal().maxCoeff(), 8.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D);
  EXPECT_GT(eig.eigenvalues()(0), -1e-12);
}

TEST(UniformLaplacian, UnreferencedVertexHasEmptyRow) {
  const gg::TriMesh g = gg::make_grid(1, 1, 2, 2);
  MatX3d V(g.V.rows() + 1, 3);
  V << g.V, Eigen::RowVector3d(5, 5, 5);
  const SpMat L = gg::uniform_laplacian(V, g.F);
  ASSERT_EQ(L.rows(), V.rows());
  EXPECT_EQ(dense(L).row(V.rows() - 1).norm(), 0.0);
}
