// Behaviour of the cloth solver on small scenes: settling under pins, draping on a sphere,
// rest-angle bending, no tunnelling through a thin box, grabbing, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/mesh/primitives.h"
#include "gg/sim/body_sdf.h"
#include "gg/sim/cloth.h"
#include "gg/sim/cloth_energy.h"
#include "gg/sim/cloth_model.h"
#include "sim/sim_test_util.h"

namespace {

using gg::MatX3d;
using gg::MatX3i;
using gg::sim::ClothParams;
using gg::sim::ClothSolver;
using gg::sim::FrameStats;

// Kinetic + gravitational energy of the solver's state (J). The membrane is nearly inextensible
// at the default compliance (its strain energy at the nominal stiffness is not what one constraint
// pass per substep stores), so the energy that must fall is the mechanical one.
double mechanical_energy(const ClothSolver& s, const gg::sim::ClothModel& model,
                         const ClothParams& p) {
  const MatX3d& X = s.positions();
  const MatX3d& V = s.velocities();
  double e = 0;
  for (int i = 0; i < X.rows(); ++i) {
    e += 0.5 * model.mass(i) * V.row(i).squaredNorm() - model.mass(i) * p.gravity.dot(X.row(i));
  }
  return e;
}

TEST(ClothSolver, SquareClothPinnedAtTwoCornersSettles) {
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.5, 16, 0.0);
  ClothParams params;
  params.self_collision = false;
  ClothSolver solver(sheet.V, sheet.F, params);
  // The two corners on the edge z = -0.25.
  std::vector<int> pins;
  for (int i = 0; i < sheet.V.rows(); ++i) {
    if (std::abs(sheet.V(i, 2) + 0.25) < 1e-9 && std::abs(std::abs(sheet.V(i, 0)) - 0.25) < 1e-9) {
      pins.push_back(i);
    }
  }
  ASSERT_EQ(pins.size(), 2u);
  solver.set_pinned(pins);
  const auto model = gg::sim::build_cloth_model(sheet.V, sheet.F, params.density, false);
  std::vector<double> energy = {mechanical_energy(solver, model, params)};
  gg::sim::FrameStats last;
  double peak_kinetic = 0;
  for (int frame = 1; frame <= 144; ++frame) {
    last = solver.step(1.0 / 24);
    peak_kinetic = std::max(peak_kinetic, last.kinetic_energy);
    if (frame % 24 == 0) energy.push_back(mechanical_energy(solver, model, params));
  }
  // The mechanical energy decreases second by second (air damping, inelastic projection).
  for (std::size_t k = 1; k < energy.size(); ++k) {
    EXPECT_LT(energy[k], energy[k - 1]) << "second " << k;
  }
  EXPECT_GT(peak_kinetic, 0.01);
  EXPECT_LT(last.kinetic_energy, 0.01 * peak_kinetic);
  EXPECT_LT(last.mean_strain, 0.03);
  EXPECT_LE(last.max_strain, params.stretch_limit + 0.01);
  EXPECT_TRUE(solver.positions().allFinite());
  for (int i : pins) EXPECT_EQ((solver.positions().row(i) - sheet.V.row(i)).norm(), 0.0);
  // It hangs: the free edge is now well below the pins.
  EXPECT_LT(solver.positions().col(1).minCoeff(), -0.35);
}

TEST(ClothSolver, ClothDroppedOnSphereRestsOnItWithoutPenetration) {
  const gg::TriMesh sphere = gg::make_icosphere(0.3, 3);
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(1.0, 16, 0.36);
  ClothParams params;
  params.sdf_cell = 0.01;
  ClothSolver solver(sheet.V, sheet.F, params);
  solver.set_body(sphere.V, sphere.F);
  gg::sim::FrameStats last;
  for (int frame = 0; frame < 48; ++frame) last = solver.step(1.0 / 24);
  const MatX3d& X = solver.positions();
  ASSERT_TRUE(X.allFinite());
  int inside = 0;
  double top = -1;
  for (int i = 0; i < X.rows(); ++i) {
    const double d = gg::sim::signed_distance_brute_force(sphere.V, sphere.F, X.row(i).transpose());
    if (d < 0) ++inside;
    if (std::abs(sheet.V(i, 0)) < 1e-9 && std::abs(sheet.V(i, 2)) < 1e-9) top = X(i, 1);
  }
  EXPECT_EQ(inside, 0);
  EXPECT_EQ(last.penetrating, 0);
  // The centre rests on the pole at about the collision thickness, the rim hangs down.
  EXPECT_NEAR(top, 0.3 + params.thickness, 0.006);
  EXPECT_LT(X.col(1).minCoeff(), 0.0);
  EXPECT_LT(last.mean_strain, 0.03);
}

// Angle (radians) at the crease between the two halves of a sheet folded about x = 0, measured
// from the crease vertex at z = 0 to the far vertices of each half.
double fold_opening(const MatX3d& X, int crease, int left, int right) {
  const Eigen::Vector3d a = X.row(left) - X.row(crease), b = X.row(right) - X.row(crease);
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

TEST(ClothSolver, RestAngleBendingKeepsAFoldWhileFlatRestUnfoldsIt) {
  // A 0.4 by 0.2 sheet with its right half folded up by 90 degrees about the line x = 0.
  gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.4, 20, 0.0);
  int crease = -1, left = -1, right = -1;
  for (int i = 0; i < sheet.V.rows(); ++i) {
    const double x = sheet.V(i, 0), z = sheet.V(i, 2);
    if (x > 0) sheet.V.row(i) << 0, x, z;
    if (std::abs(z) < 1e-9) {
      if (std::abs(x) < 1e-9) crease = i;
      if (std::abs(x + 0.2) < 1e-9) left = i;
      if (std::abs(x - 0.2) < 1e-9) right = i;
    }
  }
  ASSERT_GE(crease, 0);
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  ASSERT_NEAR(fold_opening(sheet.V, crease, left, right), std::numbers::pi / 2, 1e-9);
  for (bool flat : {false, true}) {
    ClothParams params;
    params.gravity.setZero();
    params.self_collision = false;
    params.flat_rest = flat;
    params.bend_compliance = 2e3;
    ClothSolver solver(sheet.V, sheet.F, params);
    for (int frame = 0; frame < 72; ++frame) solver.step(1.0 / 24);
    const double opening = fold_opening(solver.positions(), crease, left, right);
    if (flat) {
      EXPECT_GT(opening, 0.75 * std::numbers::pi) << "flat rest should unfold the sheet";
    } else {
      EXPECT_NEAR(opening, std::numbers::pi / 2, 0.05) << "rest angles should keep the fold";
    }
  }
}

TEST(ClothSolver, FastClothDoesNotTunnelThroughAThinBox) {
  const gg::TriMesh plate =
      gg::sim::test::box_mesh(Eigen::Vector3d(-0.5, -0.005, -0.5), Eigen::Vector3d(0.5, 0.005, 0.5));
  // A 1 cm thick plate; the cloth falls from 2 m at 400 m/s^2 and reaches it at about 40 m/s,
  // i.e. 8 plate thicknesses per substep at the default substeps.
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.3, 10, 2.0);
  ClothParams params;
  params.gravity = Eigen::Vector3d(0, -400, 0);
  params.air_damping = 0;
  params.sdf_cell = 0.004;
  ClothSolver solver(sheet.V, sheet.F, params);
  solver.set_body(plate.V, plate.F);
  double max_speed = 0;
  for (int frame = 0; frame < 12; ++frame) {
    solver.step(1.0 / 24);
    max_speed = std::max(max_speed, solver.velocities().rowwise().norm().maxCoeff());
  }
  EXPECT_GT(max_speed * (1.0 / 24 / params.substeps), 0.05);  // the scene is fast enough to test
  const MatX3d& X = solver.positions();
  ASSERT_TRUE(X.allFinite());
  EXPECT_GT(X.col(1).minCoeff(), 0.005) << "a vertex went through or into the plate";
}

TEST(ClothSolver, GrabbedVertexFollowsTheTargetAndReleases) {
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.4, 8, 0.0);
  ClothParams params;
  ClothSolver solver(sheet.V, sheet.F, params);
  const Eigen::Vector3d target(0.1, 0.3, 0.05);
  solver.grab(0, target);
  for (int frame = 0; frame < 12; ++frame) solver.step(1.0 / 24);
  EXPECT_NEAR((solver.positions().row(0).transpose() - target).norm(), 0.0, 1e-12);
  // Its neighbours were pulled along.
  EXPECT_GT(solver.positions()(1, 1), 0.1);
  solver.release();
  solver.step(1.0 / 24);
  EXPECT_LT(solver.positions()(0, 1), 0.3);  // falls again
  EXPECT_THROW(solver.grab(100000, target), gg::InvalidInputError);
}

TEST(ClothSolver, ClothStartingInsideASphereComesOutWithoutOverstretching) {
  // A sheet through the upper part of a sphere: its centre starts 10 cm deep inside (as a
  // garment can after fitting). The body push must not tear the edges at the rim of the
  // penetration: the strain limit still holds afterwards and no vertex stays inside.
  const gg::TriMesh sphere = gg::make_icosphere(0.3, 3);
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(1.0, 24, 0.2);
  ClothParams params;
  params.sdf_cell = 0.01;
  ClothSolver solver(sheet.V, sheet.F, params);
  solver.set_body(sphere.V, sphere.F);
  ASSERT_GT(solver.measure().penetrating, 0);
  gg::sim::FrameStats last;
  double worst = 0;
  for (int frame = 0; frame < 48; ++frame) {
    last = solver.step(1.0 / 24);
    worst = std::max(worst, last.max_strain);
  }
  const MatX3d& X = solver.positions();
  ASSERT_TRUE(X.allFinite());
  int inside = 0;
  for (int i = 0; i < X.rows(); ++i) {
    if (gg::sim::signed_distance_brute_force(sphere.V, sphere.F, X.row(i).transpose()) < 0) ++inside;
  }
  EXPECT_EQ(inside, 0);
  EXPECT_EQ(last.penetrating, 0);
  EXPECT_LE(last.max_strain, 0.15);
  EXPECT_LE(worst, 0.15) << "max strain over all frames";
  EXPECT_LT(last.mean_strain, 0.03);
}

// A long strip (1.5 cm edges) dropped across a bar and hanging 0.6 m down on each side: all of
// its weight hangs from the few vertices in contact with the bar, as a garment hangs from the
// shoulders. With one constraint pass per substep the edges over the bar end far past the strain
// limit; the solver must keep them within it and the strip's mean strain small.
FrameStats towel_over_bar(const ClothParams& params, int frames) {
  const gg::TriMesh strip = gg::make_grid(0.15, 1.2, 10, 80);
  MatX3d V(strip.V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) V.row(i) << strip.V(i, 0), 0.03, -strip.V(i, 1);
  const gg::TriMesh bar = gg::sim::test::box_mesh({-0.3, -0.02, -0.02}, {0.3, 0.02, 0.02});
  ClothSolver solver(V, strip.F, params);
  solver.set_body(bar.V, bar.F);
  FrameStats last;
  for (int f = 0; f < frames; ++f) last = solver.step(1.0 / 24);
  EXPECT_TRUE(solver.positions().allFinite());
  EXPECT_LT(solver.positions().col(1).minCoeff(), -0.4) << "the ends hang down";
  return last;
}

TEST(ClothSolver, StripHangingOverABarStaysWithinTheStrainLimit) {
  ClothParams params;
  params.sdf_cell = 0.005;
  const FrameStats s = towel_over_bar(params, 72);
  EXPECT_EQ(s.penetrating, 0);
  EXPECT_LE(s.max_strain, params.stretch_limit + 0.02);
  EXPECT_LT(s.mean_strain, 0.015);
}

TEST(ClothSolver, DeterministicForAThreadCountAndAcrossThem) {
  const gg::TriMesh sphere = gg::make_icosphere(0.3, 2);
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.9, 30, 0.35);
  auto run = [&](int threads) {
    gg::set_num_threads(threads);
    ClothSolver solver(sheet.V, sheet.F, ClothParams{});
    solver.set_body(sphere.V, sphere.F);
    for (int frame = 0; frame < 12; ++frame) solver.step(1.0 / 24);
    gg::set_num_threads(0);
    return MatX3d(solver.positions());
  };
  const MatX3d a = run(1), b = run(1), c = run(2);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a - c).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BodySdf, MatchesExactSignedDistanceNearTheSurface) {
  const gg::TriMesh sphere = gg::make_icosphere(0.3, 2);
  gg::sim::BodySdfOptions o;
  o.cell = 0.01;
  const gg::sim::BodySdf sdf(sphere.V, sphere.F, o);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = k * 2.399963, u = -1 + 2.0 * (k + 0.5) / 200;  // spiral of directions
    const double r = 0.2 + 0.2 * ((k * 37) % 100) / 100.0;
    const Eigen::Vector3d dir(std::sqrt(1 - u * u) * std::cos(t), u, std::sqrt(1 - u * u) * std::sin(t));
    const Eigen::Vector3d p = r * dir;
    const double exact = gg::sim::signed_distance_brute_force(sphere.V, sphere.F, p);
    Eigen::Vector3d g;
    const double d = sdf.distance(p, &g);
    EXPECT_NEAR(d, exact, 0.5 * sdf.cell_size()) << p.transpose();
    EXPECT_GT(g.normalized().dot(dir), 0.9);
    ++checked;
  }
  EXPECT_EQ(checked, 200);
  // Inside is negative, far outside grows with the distance.
  EXPECT_LT(sdf.distance(Eigen::Vector3d::Zero()), -0.25);
  EXPECT_NEAR(sdf.distance(Eigen::Vector3d(2, 0, 0)), 1.7, 0.01);
}

}  // namespace

namespace {

// Rest lengths given apart from the input shape: a sheet told that its edges are 10% shorter
// shrinks by 10% in both directions without gravity, and measure() reports strain against them.
TEST(ClothSolver, RestLengthsSetApartFromTheInputShape) {
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.4, 10, 0.0);
  ClothParams params;
  params.self_collision = false;
  params.gravity.setZero();
  params.air_damping = 5;
  ClothSolver solver(sheet.V, sheet.F, params);
  const Eigen::MatrixX2i& E = solver.edges();
  Eigen::VectorXd l0(E.rows());
  for (Eigen::Index e = 0; e < E.rows(); ++e) l0(e) = 0.9 * (sheet.V.row(E(e, 0)) - sheet.V.row(E(e, 1))).norm();
  EXPECT_EQ(solver.measure().mean_strain, 0.0);
  solver.set_rest_lengths(l0);
  EXPECT_NEAR(solver.measure().mean_strain, 1.0 / 0.9 - 1.0, 1e-9);
  for (int frame = 0; frame < 48; ++frame) solver.step(1.0 / 24);
  EXPECT_LT(solver.measure().mean_strain, 0.01);
  const MatX3d& X = solver.positions();
  EXPECT_NEAR(X.col(0).maxCoeff() - X.col(0).minCoeff(), 0.9 * 0.4, 0.015);
  EXPECT_NEAR(X.col(2).maxCoeff() - X.col(2).minCoeff(), 0.9 * 0.4, 0.015);
  EXPECT_THROW(solver.set_rest_lengths(l0.head(3)), gg::InvalidInputError);
  l0(0) = 0;
  EXPECT_THROW(solver.set_rest_lengths(l0), gg::InvalidInputError);
}

}  // namespace
