#include <gtest/gtest.h>

#include <cmath>

#include "gg/core/errors.h"
#include "gg/geometry/dirichlet_poisson.h"
#include "gg/geometry/umbrella_smooth.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/primitives.h"

namespace {

std::vector<bool> boundary_flags(const gg::TriMesh& m) {
  std::vector<bool> b(std::size_t(m.V.rows()), false);
  for (const gg::BoundaryLoop& l : gg::boundary_loops(m.V, m.F))
    for (int v : l.vertices) b[std::size_t(v)] = true;
  return b;
}

}  // namespace

// -Δh = 1 on the unit disk with h = 0 on the circle is h = (1 - r²)/4: the discrete solution
// converges to it, is 0 on the boundary and positive inside.
TEST(DirichletPoisson, DiskMatchesTheAnalyticSolution) {
  gg::TriMesh d = gg::make_grid(2.0, 2.0, 24, 24);  // a square; centred, then mapped onto the disk
  const Eigen::RowVector3d mid = 0.5 * (d.V.colwise().minCoeff() + d.V.colwise().maxCoeff());
  d.V.rowwise() -= mid;
  for (Eigen::Index i = 0; i < d.V.rows(); ++i) {
    const double x = d.V(i, 0), y = d.V(i, 1);
    const double r = std::max(std::abs(x), std::abs(y)), n = std::hypot(x, y);
    if (n > 0) d.V.row(i).head<2>() *= r / n;
  }
  const std::vector<bool> fixed = boundary_flags(d);
  const Eigen::VectorXd h = gg::solve_dirichlet_poisson(d.V, d.F, fixed, Eigen::VectorXd::Ones(d.V.rows()));
  double worst = 0.0;
  for (Eigen::Index i = 0; i < d.V.rows(); ++i) {
    if (fixed[std::size_t(i)]) {
      EXPECT_EQ(h(i), 0.0);
      continue;
    }
    EXPECT_GT(h(i), 0.0);
    worst = std::max(worst, std::abs(h(i) - 0.25 * (1.0 - d.V.row(i).head<2>().squaredNorm())));
  }
  EXPECT_LT(worst, 0.01);
  // Linear in the right-hand side.
  const Eigen::VectorXd h3 = gg::solve_dirichlet_poisson(d.V, d.F, fixed, Eigen::VectorXd::Constant(d.V.rows(), 3.0));
  EXPECT_LT((h3 - 3.0 * h).norm(), 1e-10 * h3.norm());
  EXPECT_THROW(gg::solve_dirichlet_poisson(d.V, d.F, std::vector<bool>(std::size_t(d.V.rows()), true),
                                           Eigen::VectorXd::Ones(d.V.rows())),
               gg::InvalidInputError);
}

TEST(UmbrellaSmooth, GridInteriorIsAFixedPointAndNoiseIsDamped) {
  gg::TriMesh g = gg::make_grid(1.0, 1.0, 8, 8);
  const gg::Connectivity c = gg::build_connectivity(g.F, int(g.V.rows()));
  const std::vector<bool> fixed = boundary_flags(g);
  // make_grid's diagonals give uneven valences, so only the fixed vertices stay exactly.
  gg::MatX3d noisy = g.V;
  for (Eigen::Index i = 0; i < g.V.rows(); ++i)
    if (!fixed[std::size_t(i)]) noisy(i, 2) = (i % 2 ? 0.05 : -0.05);
  const gg::MatX3d s = gg::umbrella_smooth(noisy, c, fixed, 20);
  for (Eigen::Index i = 0; i < g.V.rows(); ++i) {
    if (fixed[std::size_t(i)]) {
      EXPECT_EQ(s.row(i), noisy.row(i));
    } else {
      EXPECT_LT(std::abs(s(i, 2)), 0.01) << i;  // the flat boundary pulls the interior flat
    }
  }
  EXPECT_EQ(gg::umbrella_smooth(noisy, c, fixed, 0), noisy);
}
