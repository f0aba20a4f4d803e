#include <gtest/gtest.h>

#include <limits>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/deform/losses/chamfer_loss.h"
#include "gg/geometry/sample_surface.h"

namespace {

using gg::MatX3d;

// Brute-force reference of both Chamfer terms (with optional face mask).
gg::ChamferValue brute_force(const MatX3d& P, const MatX3d& Q, const Eigen::VectorXi& face,
                             const std::vector<bool>& mask) {
  gg::ChamferValue v;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    double best = std::numeric_limits<double>::max();
    for (Eigen::Index j = 0; j < Q.rows(); ++j)
      best = std::min(best, (P.row(i) - Q.row(j)).squaredNorm());
    v.forward += best;
  }
  v.forward /= double(P.rows());
  for (Eigen::Index j = 0; j < Q.rows(); ++j) {
    double best = std::numeric_limits<double>::max();
    Eigen::Index arg = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const double d = (P.row(i) - Q.row(j)).squaredNorm();
      if (d < best) best = d, arg = i;
    }
    if (!mask.empty() && mask[face(arg)]) {
      ++v.num_skipped;
      continue;
    }
    v.reverse += best;
  }
  v.reverse /= double(Q.rows());
  return v;
}

}  // namespace

TEST(ChamferLoss, MatchesBruteForce) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 2);
  gg::Rng rng(1);
  const auto s = gg::sample_surface(m.V, m.F, 400, rng);
  const MatX3d S = gg::make_sphere(1.0, 16, 10).V;
  const MatX3d Q = 1.3 * S + gg::test::jitter(MatX3d::Zero(S.rows(), 3), 0.1, 4);
  gg::ChamferLoss loss(Q);
  const auto v = loss.evaluate(m.V, m.F, s, {}, nullptr);
  const auto ref = brute_force(s.points, Q, s.face, {});
  EXPECT_NEAR(v.forward, ref.forward, 1e-12);
  EXPECT_NEAR(v.reverse, ref.reverse, 1e-12);
  EXPECT_GT(v.forward, 0.0);
  EXPECT_GT(v.reverse, 0.0);
}

// The trees are searched in single precision; the distances are double. On dense clouds (many
// near ties) the value stays within float resolution of the double brute force.
TEST(ChamferLoss, SinglePrecisionSearchMatchesDoubleBruteForceOnDenseClouds) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 3);
  gg::Rng rng(11);
  const auto s = gg::sample_surface(m.V, m.F, 1500, rng);
  gg::Rng rq(12);
  const auto g = gg::sample_surface(gg::test::jitter(1.05 * m.V, 0.02, 6), m.F, 1500, rq);
  // Far from the origin, where single precision is coarsest relative to the spacing.
  const Eigen::RowVector3d offset(3.0, -2.0, 1.5);
  MatX3d V = m.V, Q = g.points, P = s.points;
  V.rowwise() += offset;
  Q.rowwise() += offset;
  P.rowwise() += offset;
  gg::ChamferLoss loss(Q);
  const auto v = loss.evaluate(V, m.F, s, {}, nullptr);
  const auto ref = brute_force(P, Q, s.face, {});
  EXPECT_NEAR(v.forward, ref.forward, 1e-6 * ref.forward);
  EXPECT_NEAR(v.reverse, ref.reverse, 1e-6 * ref.reverse);
  EXPECT_GE(v.forward, ref.forward - 1e-15);  // never nearer than the true nearest point
  EXPECT_GE(v.reverse, ref.reverse - 1e-15);
}

TEST(ChamferLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 1);
  const MatX3d V = gg::test::jitter(m.V, 0.05, 9);
  gg::Rng rng(2);
  const auto s = gg::sample_surface(V, m.F, 300, rng);  // fixed (face, bary) samples
  gg::Rng rq(3);
  const auto guide = gg::sample_surface(gg::test::jitter(1.2 * m.V, 0.1, 5), m.F, 250, rq);
  gg::ChamferLoss loss(guide.points);
  for (const gg::ChamferWeights w : {gg::ChamferWeights{1.0, 0.0}, gg::ChamferWeights{0.0, 1.0},
                                     gg::ChamferWeights{20.0, 3.5}}) {
    MatX3d G;
    loss.evaluate(V, m.F, s, w, &G);
    auto E = [&](const MatX3d& X) {
      const auto v = loss.evaluate(X, m.F, s, w, nullptr);
      return w.forward * v.forward + w.reverse * v.reverse;
    };
    EXPECT_LT(gg::test::fd_max_rel_error(E, V, G, 8, 1e-6, 17), 1e-5)
        << "weights " << w.forward << " " << w.reverse;
  }
}

TEST(ChamferLoss, ZeroWhenGuideEqualsMeshSamples) {
  const gg::TriMesh m = gg::make_tube(0.5, 1.0, 16, 4);
  gg::Rng rng(4);
  const auto s = gg::sample_surface(m.V, m.F, 500, rng);
  gg::ChamferLoss loss(s.points);
  MatX3d G;
  const auto v = loss.evaluate(m.V, m.F, s, {1.0, 1.0}, &G);
  EXPECT_EQ(v.forward, 0.0);
  EXPECT_EQ(v.reverse, 0.0);
  EXPECT_EQ(v.num_skipped, 0);
  EXPECT_LT(G.norm(), 1e-14);
}

TEST(ChamferLoss, ReverseTermPullsMeshTowardUncoveredGuide) {
  // Guide = the mesh's own samples, but those on the right half moved 2 units further right:
  // nothing on the mesh covers them, the reverse term must pull the right half toward +x.
  const gg::TriMesh m = gg::make_grid(2.0, 2.0, 10, 10);
  gg::Rng rng(5);
  const auto s = gg::sample_surface(m.V, m.F, 2000, rng);
  MatX3d Q = s.points;
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    if (Q(i, 0) > 0.0) Q(i, 0) += 2.0;
  gg::ChamferLoss loss(Q);
  MatX3d G;
  const auto v0 = loss.evaluate(m.V, m.F, s, {0.0, 1.0}, &G);
  double right = 0.0, left = 0.0;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    if (m.V(i, 0) > 0.5) right += -G(i, 0);  // descent direction, x component
    if (m.V(i, 0) < -0.5) left += std::abs(G(i, 0));
  }
  EXPECT_GT(right, 0.0);
  EXPECT_LT(left, 1e-3 * right);  // the covered left half feels (almost) nothing
  // A small descent step reduces the reverse term.
  const MatX3d V1 = m.V - 0.05 * G / G.cwiseAbs().maxCoeff();
  const auto v1 = loss.evaluate(V1, m.F, s, {0.0, 1.0}, nullptr);
  EXPECT_LT(v1.reverse, v0.reverse);
}

TEST(ChamferLoss, OpeningProtectionSkipsGuideSamplesNearestToRims) {
  // Tube mesh; the guide is the same tube closed by two caps (like a watertight guide).
  const int seg = 24, rings = 6;
  const gg::TriMesh tube = gg::make_tube(0.5, 2.0, seg, rings);
  gg::Rng rng(6);
  const auto s = gg::sample_surface(tube.V, tube.F, 1500, rng);
  gg::Rng rq(7);
  const auto wall = gg::sample_surface(tube.V, tube.F, 1000, rq);
  const int ncap = 300;
  MatX3d Q(1000 + 2 * ncap, 3);
  Q.topRows(1000) = wall.points;
  for (int i = 0; i < 2 * ncap; ++i) {
    const double r = 0.5 * std::sqrt(rq.uniform()), t = 2.0 * M_PI * rq.uniform();
    Q.row(1000 + i) << r * std::sin(t), i < ncap ? -1.0 : 1.0, r * std::cos(t);
  }
  gg::ChamferLoss loss(Q);
  const auto unprotected = loss.evaluate(tube.V, tube.F, s, {}, nullptr);
  EXPECT_EQ(unprotected.num_skipped, 0);

  const auto mask = gg::rim_faces(tube.num_vertices(), tube.F, gg::test::tube_loops(seg, rings), 1);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), true), 2 * 2 * seg);  // one ring of quads per rim
  loss.set_protected_faces(mask);
  MatX3d G;
  const auto v = loss.evaluate(tube.V, tube.F, s, {0.0, 1.0}, &G);
  const auto ref = brute_force(s.points, Q, s.face, mask);
  EXPECT_EQ(v.num_skipped, ref.num_skipped);
  EXPECT_NEAR(v.reverse, ref.reverse, 1e-12);
  // Most cap samples (all but those near the axis, whose nearest mesh sample is still on the rim
  // ring) and only a few wall samples are skipped.
  EXPECT_GT(v.num_skipped, 2 * ncap * 9 / 10);
  EXPECT_LT(v.num_skipped, 2 * ncap + 1000 * 2 / rings);
  EXPECT_LT(v.reverse, unprotected.reverse);
  // With the caps skipped, the rim vertices feel no inward pull (radial gradient component).
  double inward = 0.0;
  for (const auto& loop : gg::test::tube_loops(seg, rings)) {
    for (int vi : loop) {
      const Eigen::RowVector3d radial(tube.V(vi, 0), 0.0, tube.V(vi, 2));
      inward = std::max(inward, G.row(vi).dot(radial));  // > 0: descent points toward the axis
    }
  }
  MatX3d G0;
  loss.set_protected_faces({});
  loss.evaluate(tube.V, tube.F, s, {0.0, 1.0}, &G0);
  double inward0 = 0.0;
  for (const auto& loop : gg::test::tube_loops(seg, rings)) {
    for (int vi : loop)
      inward0 =
          std::max(inward0, G0.row(vi).dot(Eigen::RowVector3d(tube.V(vi, 0), 0.0, tube.V(vi, 2))));
  }
  EXPECT_LT(inward, 0.1 * inward0);
}

TEST(ChamferLoss, RimFacesRings) {
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 4, 4);
  const std::vector<std::vector<int>> loops = {gg::test::grid_boundary_loop(4, 4)};
  auto count = [](const std::vector<bool>& v) { return std::count(v.begin(), v.end(), true); };
  EXPECT_EQ(count(gg::rim_faces(m.num_vertices(), m.F, loops, 0)), 0);
  EXPECT_EQ(count(gg::rim_faces(m.num_vertices(), m.F, loops, 1)), 32 - 8);  // inner 2x2 cells free
  EXPECT_EQ(count(gg::rim_faces(m.num_vertices(), m.F, loops, 2)), 32);
  EXPECT_THROW(gg::rim_faces(m.num_vertices(), m.F, {{0, 1, 99}}, 1), gg::InvalidInputError);
}

TEST(ChamferLoss, DeterministicAcrossThreadCounts) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 3);
  gg::Rng rng(8), rq(9);
  const auto s = gg::sample_surface(m.V, m.F, 5000, rng);
  const auto q = gg::sample_surface(gg::test::jitter(m.V, 0.05, 1), m.F, 5000, rq);
  gg::ChamferLoss loss(q.points);
  MatX3d G1, G2;
  gg::set_num_threads(1);
  const auto v1 = loss.evaluate(m.V, m.F, s, {2.0, 1.0}, &G1);
  gg::set_num_threads(2);
  const auto v2 = loss.evaluate(m.V, m.F, s, {2.0, 1.0}, &G2);
  gg::set_num_threads(0);
  EXPECT_EQ(v1.forward, v2.forward);
  EXPECT_EQ(v1.reverse, v2.reverse);
  EXPECT_EQ(G1, G2);
}

TEST(ChamferLoss, RejectsBadInput) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 0);
  gg::Rng rng(1);
  const auto s = gg::sample_surface(m.V, m.F, 10, rng);
  gg::ChamferLoss empty;
  EXPECT_THROW(empty.evaluate(m.V, m.F, s, {}, nullptr), gg::InvalidInputError);
  EXPECT_THROW(empty.set_guide_points(MatX3d(0, 3)), gg::InvalidInputError);
  gg::ChamferLoss loss(s.points);
  EXPECT_THROW(loss.evaluate(m.V, m.F, gg::SurfaceSamples{}, {}, nullptr), gg::InvalidInputError);
  loss.set_protected_faces(std::vector<bool>(3, false));
  EXPECT_THROW(loss.evaluate(m.V, m.F, s, {}, nullptr), gg::InvalidInputError);
}

TEST(ChamferLoss, HintsChangeNeitherValueNorGradient) {
  // Hints only bound the nearest-neighbour searches: good ones (the previous evaluation's),
  // arbitrary ones and lists of the wrong length all give the unhinted value and gradient.
  const gg::TriMesh m = gg::make_icosphere(1.0, 2);
  const MatX3d V = gg::test::jitter(m.V, 0.05, 21);
  gg::Rng rng(5);
  const auto s = gg::sample_surface(V, m.F, 500, rng);
  gg::Rng rq(6);
  const auto guide = gg::sample_surface(gg::test::jitter(1.2 * m.V, 0.1, 7), m.F, 400, rq);
  gg::ChamferLoss loss(guide.points);
  const gg::ChamferWeights w{2.0, 3.0};
  MatX3d G0;
  const auto v0 = loss.evaluate(V, m.F, s, w, &G0);

  gg::ChamferHints hints;
  MatX3d G1;
  const auto v1 = loss.evaluate(V, m.F, s, w, &G1, &hints);  // empty hints: filled
  ASSERT_EQ(hints.forward.size(), std::size_t(s.size()));
  ASSERT_EQ(hints.reverse.size(), std::size_t(guide.points.rows()));
  EXPECT_EQ(v1.forward, v0.forward);
  EXPECT_EQ(v1.reverse, v0.reverse);
  EXPECT_EQ(G1, G0);

  // Moved a little: hints from the old positions against a fresh unhinted evaluation.
  const MatX3d V2 = gg::test::jitter(V, 0.01, 22);
  MatX3d Gref, Ghint;
  const auto ref = loss.evaluate(V2, m.F, s, w, &Gref);
  const auto hinted = loss.evaluate(V2, m.F, s, w, &Ghint, &hints);
  EXPECT_DOUBLE_EQ(hinted.forward, ref.forward);
  EXPECT_DOUBLE_EQ(hinted.reverse, ref.reverse);
  EXPECT_LT((Ghint - Gref).cwiseAbs().maxCoeff(), 1e-12);

  // Arbitrary (bad) hints, including out-of-range ones.
  gg::ChamferHints bad;
  bad.forward.assign(std::size_t(s.size()), 3u);
  bad.reverse.assign(std::size_t(guide.points.rows()), 1000000u);
  const auto vb = loss.evaluate(V2, m.F, s, w, nullptr, &bad);
  EXPECT_DOUBLE_EQ(vb.forward, ref.forward);
  EXPECT_DOUBLE_EQ(vb.reverse, ref.reverse);
  const auto brute = brute_force(s.points, guide.points, s.face, {});
  EXPECT_NEAR(v0.forward, brute.forward, 1e-12);
}
