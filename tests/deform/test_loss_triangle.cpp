#include <gtest/gtest.h>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/deform/losses/triangle_loss.h"

namespace {

using gg::MatX3d;
using gg::TriangleLoss;

}  // namespace

TEST(TriangleLoss, ZeroAtTemplateAndAtSimilarCopies) {
  const gg::TriMesh ico = gg::make_icosphere(1.0, 2);
  const gg::TriMesh grid = gg::test::perturbed_grid(5, 4, 3);
  for (const gg::TriMesh* m : {&ico, &grid}) {
    TriangleLoss loss(m->V, m->F);
    MatX3d G;
    const auto v0 = loss.evaluate(m->V, &G);
    EXPECT_NEAR(v0.total(), 0.0, 1e-28);
    EXPECT_NEAR(v0.scale, 1.0, 1e-14);
    EXPECT_LT(G.norm(), 1e-13);
    const Eigen::Matrix3d R = gg::test::rotation({1.0, 2.0, -0.5}, 0.7);  // 40 degrees
    const Eigen::RowVector3d t(0.4, -3.0, 2.0);
    const MatX3d V = (1.7 * m->V * R.transpose()).rowwise() + t;
    const auto v = loss.evaluate(V, &G);
    EXPECT_NEAR(v.total(), 0.0, 1e-24);
    EXPECT_NEAR(v.scale, 1.7, 1e-12);
    EXPECT_EQ(v.num_penalised_faces, 0);
    EXPECT_LT(G.norm(), 1e-10);
  }
}

TEST(TriangleLoss, EdgeTermUsesTheBestGlobalScale) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 1);
  TriangleLoss loss(m.V, m.F);
  const MatX3d V = gg::test::jitter(1.3 * m.V, 0.08, 2);
  const auto v = loss.evaluate(V, nullptr);
  // Brute-force the minimum over s of mean ((l - s l0) / (s l0))^2 near s*.
  auto edge_term = [&](double s) {
    double e = 0.0;
    int n = 0;
    for (int f = 0; f < m.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
        if (a > b) continue;  // every interior edge once (closed mesh: each edge seen twice)
        const double l0 = (m.V.row(a) - m.V.row(b)).norm(), l = (V.row(a) - V.row(b)).norm();
        e += std::pow((l - s * l0) / (s * l0), 2);
        ++n;
      }
    }
    return e / n;
  };
  EXPECT_NEAR(edge_term(v.scale), v.edge, 1e-14);
  EXPECT_LT(v.edge, edge_term(v.scale * 1.001));
  EXPECT_LT(v.edge, edge_term(v.scale * 0.999));
  EXPECT_GT(v.edge, 0.0);
}

TEST(TriangleLoss, PenalisesShrunkAndInvertedFaces) {
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 4, 4);
  TriangleLoss loss(m.V, m.F);
  // Centre vertex (2,2) = index 12, pushed past its neighbour (3,2) = 13: adjacent faces invert.
  MatX3d V = m.V;
  V(12, 0) += 0.4;
  const auto v = loss.evaluate(V, nullptr);
  EXPECT_GT(v.num_penalised_faces, 0);
  EXPECT_GT(v.area, 0.0);
  // Flipping the whole grid upside down (normals opposite the template's) is penalised on every
  // face even though all edge lengths are kept.
  MatX3d flipped = m.V;
  flipped.col(2) *= -1.0;
  flipped.col(1) *= -1.0;  // a rotation by 180 degrees about x: lengths kept, normals reversed
  const auto vf = loss.evaluate(flipped, nullptr);
  EXPECT_NEAR(vf.edge, 0.0, 1e-28);
  EXPECT_EQ(vf.num_penalised_faces, m.num_faces());
  EXPECT_NEAR(vf.area, std::pow(0.1 + 1.0, 2), 1e-12);
}

TEST(TriangleLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh ico = gg::make_icosphere(1.0, 1);
  const gg::TriMesh tube = gg::make_tube(0.5, 1.0, 10, 4);
  const gg::TriMesh grid = gg::test::perturbed_grid(5, 5, 7);
  const std::pair<const gg::TriMesh*, double> cases[] = {{&ico, 0.3}, {&tube, 0.12}, {&grid, 0.08}};
  for (const auto& [m, amp] : cases) {
    TriangleLoss loss(m->V, m->F, {.tau = 0.5});
    // Large noise so that some faces shrink below tau or flip and the area term (and its
    // dependence on the global scale) is active.
    const MatX3d V = gg::test::jitter(1.2 * m->V, amp, 11);
    MatX3d G;
    const auto v = loss.evaluate(V, &G);
    ASSERT_GT(v.num_penalised_faces, 0) << m->num_faces();
    ASSERT_LT(v.num_penalised_faces, m->num_faces());
    auto E = [&](const MatX3d& X) { return loss.evaluate(X, nullptr).total(); };
    EXPECT_LT(gg::test::fd_max_rel_error(E, V, G, 10, 1e-6, 5), 1e-5);
  }
}

TEST(TriangleLoss, RejectsBadInput) {
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 2, 2);
  gg::MatX3i bad = m.F;
  bad(0, 0) = -1;
  EXPECT_THROW(TriangleLoss(m.V, bad), gg::InvalidInputError);
  EXPECT_THROW(TriangleLoss(MatX3d::Zero(m.V.rows(), 3), m.F), gg::InvalidInputError);
  EXPECT_THROW(TriangleLoss(m.V, m.F, {.tau = -1.0}), gg::InvalidInputError);
  TriangleLoss loss(m.V, m.F);
  EXPECT_THROW(loss.evaluate(MatX3d::Zero(2, 3), nullptr), gg::InvalidInputError);
}
