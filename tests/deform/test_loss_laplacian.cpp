#include <gtest/gtest.h>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/deform/losses/laplacian_loss.h"

namespace {

using gg::LaplacianLoss;
using gg::LaplacianLossOptions;
using gg::LaplacianWeights;
using gg::MatX3d;

const LaplacianLossOptions kAllOptions[] = {
    {LaplacianWeights::kUniform, true},
    {LaplacianWeights::kCotangent, true},
    {LaplacianWeights::kUniform, false},
    {LaplacianWeights::kCotangent, false},
};

}  // namespace

TEST(LaplacianLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh grid = gg::test::perturbed_grid(6, 5, 1);
  const gg::TriMesh ico = gg::make_icosphere(1.0, 2);
  for (const gg::TriMesh* m : {&grid, &ico}) {
    const MatX3d V = gg::test::jitter(m->V, 0.05, 2);
    for (const auto& opt : kAllOptions) {
      LaplacianLoss loss(m->V, m->F, opt);
      MatX3d G;
      const double e = loss.evaluate(V, &G);
      EXPECT_GT(e, 0.0);
      auto E = [&](const MatX3d& X) { return loss.evaluate(X, nullptr); };
      EXPECT_LT(gg::test::fd_max_rel_error(E, V, G, 6, 1e-5, 3), 1e-6);
    }
  }
}

TEST(LaplacianLoss, DisplacementVariantIsZeroAtTemplateAndTranslationInvariant) {
  const gg::TriMesh m = gg::make_tube(0.5, 1.5, 16, 6);
  for (const auto& opt : kAllOptions) {
    if (!opt.on_displacement) continue;
    LaplacianLoss loss(m.V, m.F, opt);
    MatX3d G;
    EXPECT_EQ(loss.evaluate(m.V, &G), 0.0);
    EXPECT_EQ(G.norm(), 0.0);
    const Eigen::RowVector3d t(0.3, -2.0, 1.1);
    EXPECT_LT(loss.evaluate(m.V.rowwise() + t, nullptr), 1e-24);
    const MatX3d V = gg::test::jitter(m.V, 0.05, 4);
    EXPECT_NEAR(loss.evaluate(V.rowwise() + t, nullptr), loss.evaluate(V, nullptr),
                1e-10 * loss.evaluate(V, nullptr));
  }
}

TEST(LaplacianLoss, RawPositionVariantRewardsShrinkingDisplacementVariantDoesNot) {
  // The classic term on positions drops when a curved garment shrinks (the shrinking bias);
  // on the displacement from the template, shrinking costs energy.
  const gg::TriMesh m = gg::make_icosphere(1.0, 2);
  LaplacianLoss raw(m.V, m.F, {LaplacianWeights::kUniform, false});
  LaplacianLoss disp(m.V, m.F, {LaplacianWeights::kUniform, true});
  EXPECT_GT(raw.evaluate(m.V, nullptr), 0.0);
  EXPECT_NEAR(raw.evaluate(0.5 * m.V, nullptr), 0.25 * raw.evaluate(m.V, nullptr), 1e-15);
  EXPECT_GT(disp.evaluate(0.5 * m.V, nullptr), 0.0);
  // Normalised by the template's mean edge length: a scaled copy of the whole problem gives the
  // same value.
  LaplacianLoss disp3(3.0 * m.V, m.F, {LaplacianWeights::kUniform, true});
  const MatX3d V = gg::test::jitter(m.V, 0.05, 5);
  EXPECT_NEAR(disp3.evaluate(3.0 * V, nullptr), disp.evaluate(V, nullptr),
              1e-12 * disp.evaluate(V, nullptr));
  EXPECT_NEAR(disp3.mean_edge_length(), 3.0 * disp.mean_edge_length(), 1e-12);
}

TEST(LaplacianLoss, UniformOperatorValues) {
  // On a planar grid the uniform Laplacian of an interior vertex is x_i - mean of its neighbours;
  // rows sum to zero, and a linear field has zero Laplacian wherever the neighbourhood is
  // symmetric (interior of a regular grid with alternating diagonals: not in general) -- so check
  // row sums and the diagonal only.
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 3, 3);
  LaplacianLoss loss(m.V, m.F);
  const auto& L = loss.laplacian();
  const Eigen::VectorXd rows = L * Eigen::VectorXd::Ones(m.num_vertices());
  EXPECT_LT(rows.cwiseAbs().maxCoeff(), 1e-15);
  for (int i = 0; i < m.num_vertices(); ++i) EXPECT_EQ(L.coeff(i, i), 1.0);
  EXPECT_NEAR(loss.mean_edge_length(), (24 * (1.0 / 3) + 9 * std::sqrt(2.0) / 3) / 33, 1e-12);
}

TEST(LaplacianLoss, RejectsBadInput) {
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 2, 2);
  gg::MatX3i bad = m.F;
  bad(0, 0) = 100;
  EXPECT_THROW(LaplacianLoss(m.V, bad), gg::InvalidInputError);
  LaplacianLoss loss(m.V, m.F);
  EXPECT_THROW(loss.evaluate(MatX3d::Zero(3, 3), nullptr), gg::InvalidInputError);
}
