#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gg/core/rng.h"
#include "gg/deform/losses/repulsion_loss.h"
#include "gg/mesh/primitives.h"

namespace {

// Two parallel 1x1 sheets 1.0 apart in z (far in the template), as one mesh.
gg::TriMesh two_sheets(int n) {
  const gg::TriMesh a = gg::make_grid(1.0, 1.0, n, n);
  gg::TriMesh m;
  const Eigen::Index nv = a.V.rows(), nf = a.F.rows();
  m.V.resize(2 * nv, 3);
  m.V.topRows(nv) = a.V;
  m.V.bottomRows(nv) = a.V;
  m.V.bottomRows(nv).col(2).array() += 1.0;
  m.F.resize(2 * nf, 3);
  m.F.topRows(nf) = a.F;
  m.F.bottomRows(nf) = a.F.array() + int(nv);
  return m;
}

}  // namespace

TEST(RepulsionLoss, ZeroAtTemplateAndForNeighbours) {
  const gg::TriMesh m = two_sheets(8);
  const gg::RepulsionLoss loss(m.V, m.F);
  int pairs = -1;
  EXPECT_EQ(loss.evaluate(m.V, nullptr, &pairs), 0.0);
  EXPECT_EQ(pairs, 0);
  // Moderate shrinking keeps every pair that was far apart in the template farther than r.
  gg::MatX3d V = m.V;
  V.topRows(m.V.rows() / 2) *= 0.7;
  EXPECT_EQ(loss.evaluate(V, nullptr), 0.0);
  // Crumpling a sheet to a fifth brings points together that were far apart: a self-contact.
  V.topRows(m.V.rows() / 2) = m.V.topRows(m.V.rows() / 2) * 0.2;
  EXPECT_GT(loss.evaluate(V, nullptr), 0.0);
}

TEST(RepulsionLoss, SheetsPushedTogetherArePushedApart) {
  const gg::TriMesh m = two_sheets(8);
  const gg::RepulsionLoss loss(m.V, m.F);
  gg::MatX3d V = m.V;
  const Eigen::Index nv = m.V.rows() / 2;
  V.bottomRows(nv).col(2).array() = 0.3 * loss.radius();  // the top sheet almost on the bottom one
  gg::MatX3d g;
  int pairs = 0;
  const double e = loss.evaluate(V, &g, &pairs);
  EXPECT_GT(e, 0.0);
  EXPECT_GE(pairs, int(nv));
  // Descent moves the top sheet up and the bottom sheet down.
  EXPECT_LT(g.bottomRows(nv).col(2).sum(), 0.0);
  EXPECT_GT(g.topRows(nv).col(2).sum(), 0.0);
}

TEST(RepulsionLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh m = two_sheets(6);
  const gg::RepulsionLoss loss(m.V, m.F);
  gg::Rng rng(5);
  gg::MatX3d V = m.V;
  const Eigen::Index nv = m.V.rows() / 2;
  V.bottomRows(nv).col(2).array() = 0.5 * loss.radius();
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) V(i, k) += 0.05 * loss.radius() * rng.uniform(-1, 1);
  gg::MatX3d g;
  loss.evaluate(V, &g);
  for (int trial = 0; trial < 5; ++trial) {
    gg::MatX3d D(V.rows(), 3);
    for (Eigen::Index i = 0; i < D.rows(); ++i)
      for (int k = 0; k < 3; ++k) D(i, k) = rng.uniform(-1, 1);
    D /= D.norm();
    const double h = 1e-6 * loss.radius();
    const double fd = (loss.evaluate(V + h * D, nullptr) - loss.evaluate(V - h * D, nullptr)) / (2 * h);
    const double an = (g.array() * D.array()).sum();
    EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "trial " << trial;
  }
}

// The candidate list gives the fresh search's pairs, value and gradient exactly, while the top
// sheet is lowered onto the bottom one in small steps (reused lists) and in one jump (a rebuild).
TEST(RepulsionLoss, CandidateListMatchesAFreshSearchExactly) {
  const gg::TriMesh m = two_sheets(10);
  const gg::RepulsionLoss loss(m.V, m.F);
  const double r = loss.radius();
  const Eigen::Index nv = m.V.rows() / 2;
  gg::Rng rng(11);
  gg::RepulsionCandidates cand;
  gg::MatX3d V = m.V;
  V.bottomRows(nv).col(2).array() = 3.0 * r;
  int steps = 0, touching = 0;
  auto check = [&](const gg::MatX3d& X) {
    gg::MatX3d g_fresh, g_cand;
    int p_fresh = -1, p_cand = -2;
    const double e_fresh = loss.evaluate(X, &g_fresh, &p_fresh);
    const double e_cand = loss.evaluate(X, &g_cand, &p_cand, &cand);
    EXPECT_EQ(e_fresh, e_cand);
    EXPECT_EQ(p_fresh, p_cand);
    EXPECT_TRUE(g_fresh == g_cand);
    ++steps;
    touching += p_fresh > 0;
  };
  for (int s = 0; s < 60; ++s) {
    V.bottomRows(nv).col(2).array() -= 0.05 * r;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      for (int k = 0; k < 3; ++k) V(i, k) += 0.01 * r * rng.uniform(-1, 1);
    check(V);
  }
  EXPECT_GT(touching, 20);                // the sheets came within r of each other
  EXPECT_LT(cand.builds, steps / 3);      // most steps reused the list
  // Moving, turning and growing the whole garment keeps the list (its affine part is taken out).
  const long before = cand.builds;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const gg::MatX3d moved = ((1.05 * V * Rz.transpose()).rowwise() + Eigen::RowVector3d(3.0, -2.0, 1.0)).eval();
  check(moved);
  EXPECT_EQ(cand.builds, before);
  V.bottomRows(nv).col(0).array() += 2.0 * r;  // one sheet slides far beyond the skin: rebuild
  check(V);
  EXPECT_EQ(cand.builds, before + 1);
}
