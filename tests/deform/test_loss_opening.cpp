#include <gtest/gtest.h>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/deform/losses/opening_loss.h"

namespace {

using gg::MatX3d;
using gg::OpeningLoss;

constexpr int kSeg = 16, kRings = 4;

// Squeezes the vertices of `loop` toward the plane x = 0 (factor 1 = unchanged, 0 = a slit).
MatX3d squeeze(MatX3d V, const std::vector<int>& loop, double factor) {
  for (int v : loop) V(v, 0) *= factor;
  return V;
}

}  // namespace

TEST(OpeningLoss, RatioOfKnownShapes) {
  // Unit square: area 1, perimeter 4.
  MatX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  EXPECT_NEAR(gg::opening_ratio(V, {0, 1, 2, 3}), 1.0 / 16.0, 1e-15);
  // Same square tilted out of plane and moved far away: unchanged.
  const Eigen::Matrix3d R = gg::test::rotation({1, 1, 0}, 1.0);
  const MatX3d W = (V * R.transpose()).rowwise() + Eigen::RowVector3d(100, -50, 20);
  EXPECT_NEAR(gg::opening_ratio(W, {0, 1, 2, 3}), 1.0 / 16.0, 1e-12);
}

TEST(OpeningLoss, ZeroAtTemplateAndSimilarCopies) {
  const gg::TriMesh m = gg::make_tube(0.5, 1.0, kSeg, kRings);
  for (bool one_sided : {true, false}) {
    OpeningLoss loss(m.V, gg::test::tube_loops(kSeg, kRings), {.one_sided = one_sided});
    MatX3d G;
    EXPECT_EQ(loss.evaluate(m.V, &G), 0.0);
    EXPECT_EQ(G.norm(), 0.0);
    const Eigen::Matrix3d R = gg::test::rotation({0.2, 1, 0.3}, 2.0);
    const MatX3d V = (2.5 * m.V * R.transpose()).rowwise() + Eigen::RowVector3d(1, 2, 3);
    EXPECT_LT(loss.evaluate(V, nullptr), 1e-24);
  }
}

TEST(OpeningLoss, PositiveWhenSqueezedIntoASlit) {
  const gg::TriMesh m = gg::make_tube(0.5, 1.0, kSeg, kRings);
  const auto loops = gg::test::tube_loops(kSeg, kRings);
  OpeningLoss loss(m.V, loops);
  double previous = 0.0;
  for (double factor : {0.8, 0.5, 0.2, 0.02}) {
    const MatX3d V = squeeze(m.V, loops[1], factor);
    const double e = loss.evaluate(V, nullptr);
    EXPECT_GT(e, previous) << factor;
    previous = e;
    // Only the squeezed loop changed.
    const Eigen::VectorXd rel = loss.relative_ratios(V);
    EXPECT_NEAR(rel(0), 1.0, 1e-12);
    EXPECT_LT(rel(1), 1.0);
  }
  // Nearly a slit: r/r0 -> 0, so the squeezed loop contributes almost 1 to the mean of two.
  EXPECT_GT(previous, 0.45);
  EXPECT_LE(previous, 0.5);
}

TEST(OpeningLoss, OneSidedIgnoresEnlargedOpenings) {
  // Template with an elliptic hem; the deformed garment makes it round (r grows) and larger.
  const gg::TriMesh m = gg::make_tube(0.5, 1.0, kSeg, kRings);
  const auto loops = gg::test::tube_loops(kSeg, kRings);
  const MatX3d V0 = squeeze(m.V, loops[0], 0.5);
  OpeningLoss one(V0, loops, {.one_sided = true});
  OpeningLoss two(V0, loops, {.one_sided = false});
  MatX3d V = m.V;
  for (int v : loops[0]) V.row(v) *= 1.5;  // round and wider
  EXPECT_GT(one.relative_ratios(V)(0), 1.0);
  MatX3d G;
  EXPECT_EQ(one.evaluate(V, &G), 0.0);
  EXPECT_EQ(G.norm(), 0.0);
  EXPECT_GT(two.evaluate(V, nullptr), 0.0);
  // A uniformly enlarged opening keeps its ratio: zero for both variants.
  MatX3d U = V0;
  for (int v : loops[1]) U.row(v) = 1.4 * U.row(v) + Eigen::RowVector3d(0, 0.2, 0);
  EXPECT_LT(one.evaluate(U, nullptr), 1e-24);
  EXPECT_LT(two.evaluate(U, nullptr), 1e-24);
}

TEST(OpeningLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh tube = gg::make_tube(0.5, 1.0, kSeg, kRings);
  const auto loops = gg::test::tube_loops(kSeg, kRings);
  const gg::TriMesh grid = gg::make_grid(1.0, 1.0, 5, 4);
  const std::vector<std::vector<int>> grid_loops = {gg::test::grid_boundary_loop(5, 4)};
  for (bool one_sided : {true, false}) {
    {
      OpeningLoss loss(tube.V, loops, {.one_sided = one_sided});
      // Both loops pinched (one-sided term active on both) plus noise, out of plane too.
      const MatX3d V =
          gg::test::jitter(squeeze(squeeze(tube.V, loops[0], 0.6), loops[1], 0.3), 0.03, 1);
      MatX3d G;
      ASSERT_GT(loss.evaluate(V, &G), 0.0);
      auto E = [&](const MatX3d& X) { return loss.evaluate(X, nullptr); };
      EXPECT_LT(gg::test::fd_max_rel_error(E, V, G, 8, 1e-6, 2), 1e-6);
    }
    {
      OpeningLoss loss(grid.V, grid_loops, {.one_sided = one_sided});
      const MatX3d V = gg::test::jitter(squeeze(grid.V, grid_loops[0], 0.7), 0.05, 3);
      MatX3d G;
      ASSERT_GT(loss.evaluate(V, &G), 0.0);
      auto E = [&](const MatX3d& X) { return loss.evaluate(X, nullptr); };
      EXPECT_LT(gg::test::fd_max_rel_error(E, V, G, 8, 1e-6, 4), 1e-6);
    }
  }
}

TEST(OpeningLoss, NoLoopsIsZeroAndBadLoopsThrow) {
  const gg::TriMesh m = gg::make_tube(0.5, 1.0, kSeg, kRings);
  OpeningLoss none(m.V, {});
  MatX3d G;
  EXPECT_EQ(none.evaluate(m.V, &G), 0.0);
  EXPECT_EQ(G.rows(), m.V.rows());
  EXPECT_THROW(OpeningLoss(m.V, {{0, 1}}), gg::InvalidInputError);
  EXPECT_THROW(OpeningLoss(m.V, {{0, 1, 1000}}), gg::InvalidInputError);
  EXPECT_THROW(OpeningLoss(m.V, {{0, 1, 0, 1}}), gg::InvalidInputError);  // encloses no area
  EXPECT_THROW(none.evaluate(MatX3d::Zero(3, 3), nullptr), gg::InvalidInputError);
}
