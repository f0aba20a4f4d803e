// Value and gradient of the cloth energies against central finite differences, and the dihedral
// angle's sign and range.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "gg/mesh/primitives.h"
#include "gg/sim/cloth_energy.h"
#include "gg/sim/cloth_model.h"

namespace {

using gg::MatX3d;
using gg::MatX3i;

// A 3 by 3 vertex grid of 8 triangles, 0.1 m spacing, in the XZ plane.
void small_sheet(MatX3d& V, MatX3i& F) {
  V.resize(9, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) V.row(j * 3 + i) << 0.1 * i, 0, 0.1 * j;
  F.resize(8, 3);
  int f = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int v = j * 3 + i;
      F.row(f++) << v, v + 3, v + 1;
      F.row(f++) << v + 1, v + 3, v + 4;
    }
}

template <class Energy>
void check_gradient(const MatX3d& V0, Energy energy, double tol) {
  MatX3d g;
  energy(V0, &g);
  const double h = 1e-6;
  double max_abs = 0, max_err = 0;
  for (int i = 0; i < V0.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      MatX3d Vp = V0, Vm = V0;
      Vp(i, k) += h;
      Vm(i, k) -= h;
      const double fd = (energy(Vp, nullptr) - energy(Vm, nullptr)) / (2 * h);
      max_abs = std::max(max_abs, std::abs(fd));
      max_err = std::max(max_err, std::abs(fd - g(i, k)));
    }
  EXPECT_GT(max_abs, 0.0);
  EXPECT_LT(max_err, tol * std::max(1.0, max_abs)) << "max |fd| " << max_abs;
}

TEST(ClothEnergy, DihedralAngleSignAndGradient) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0.3, 1, 0);
  for (double angle : {-2.5, -1.0, -0.2, 0.0, 0.3, 1.2, 2.8}) {
    // Face 2 (b, a, d) rotated by `angle` about the edge out of the plane of face 1.
    const Eigen::Vector3d d(0.6, -std::cos(angle), std::sin(angle));
    Eigen::Matrix<double, 3, 4> g;
    const double theta = gg::sim::dihedral_angle(a, b, c, d, &g);
    EXPECT_NEAR(std::abs(theta), std::abs(angle), 1e-12);
    // Folding toward n1 = +Z gives a negative angle.
    if (angle != 0) {
      EXPECT_EQ(theta < 0, angle > 0) << angle;
    }
    const double h = 1e-6;
    for (int v = 0; v < 4; ++v)
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d q[4] = {a, b, c, d}, r[4] = {a, b, c, d};
        q[v](k) += h;
        r[v](k) -= h;
        const double fd = (gg::sim::dihedral_angle(q[0], q[1], q[2], q[3]) -
                           gg::sim::dihedral_angle(r[0], r[1], r[2], r[3])) /
                          (2 * h);
        EXPECT_NEAR(g(k, v), fd, 1e-6) << "angle " << angle << " vertex " << v << " axis " << k;
      }
  }
}

TEST(ClothEnergy, StretchGradientMatchesFiniteDifferences) {
  MatX3d V;
  MatX3i F;
  small_sheet(V, F);
  const auto model = gg::sim::build_cloth_model(V, F, 0.15, false);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  MatX3d X = V;
  for (int i = 0; i < X.size(); ++i) X.data()[i] += u(rng);
  check_gradient(
      X, [&](const MatX3d& P, MatX3d* g) { return gg::sim::stretch_energy(P, model, 500.0, g); },
      1e-6);
  EXPECT_NEAR(gg::sim::stretch_energy(V, model, 500.0), 0.0, 1e-15);
  EXPECT_GT(gg::sim::stretch_energy(X, model, 500.0), 0.0);
}

TEST(ClothEnergy, BendingGradientMatchesFiniteDifferencesForBothRestModes) {
  MatX3d V;
  MatX3i F;
  small_sheet(V, F);
  // A curved rest shape so measured and flat rest angles differ.
  for (int i = 0; i < V.rows(); ++i) V(i, 1) = 0.3 * V(i, 0) * V(i, 0) + 0.1 * V(i, 2) * V(i, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  MatX3d X = V;
  for (int i = 0; i < X.size(); ++i) X.data()[i] += u(rng);
  for (bool flat : {false, true}) {
    const auto model = gg::sim::build_cloth_model(V, F, 0.15, flat);
    EXPECT_EQ(model.H.rows(), 8);  // interior edges of the 3 by 3 grid
    check_gradient(
        X, [&](const MatX3d& P, MatX3d* g) { return gg::sim::bending_energy(P, model, 1e-3, g); },
        1e-6);
    const double at_rest = gg::sim::bending_energy(V, model, 1e-3);
    if (flat) {
      EXPECT_GT(at_rest, 1e-9);
    } else {
      EXPECT_NEAR(at_rest, 0.0, 1e-18);
    }
  }
}

TEST(ClothEnergy, ModelMassesAndRestLengths) {
  MatX3d V;
  MatX3i F;
  small_sheet(V, F);
  const auto model = gg::sim::build_cloth_model(V, F, 0.2, false);
  EXPECT_NEAR(model.mass.sum(), 0.2 * 0.04, 1e-12);  // 0.2 m by 0.2 m at 0.2 kg/m^2
  EXPECT_EQ(model.E.rows(), 16);
  EXPECT_NEAR(model.edge_area.sum(), 0.04, 1e-12);
  EXPECT_NEAR(model.median_edge_length, 0.1, 1e-12);
}

}  // namespace
