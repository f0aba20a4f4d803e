// relax_slivers: badly shaped triangles after a deformation are mended by small tangential moves
// that never lower the smallest angle, never flip a triangle and leave boundaries on their lines.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/relax_slivers.h"

namespace {

// The grid vertex nearest to (x, y).
int nearest_vertex(const gg::TriMesh& m, double x, double y) {
  int best = 0;
  for (int v = 0; v < int(m.V.rows()); ++v)
    if (std::hypot(m.V(v, 0) - x, m.V(v, 1) - y) < std::hypot(m.V(best, 0) - x, m.V(best, 1) - y)) best = v;
  return best;
}

TEST(RelaxSlivers, MendsASliverInThePlaneWithoutFlipsOrMovingTheBoundary) {
  gg::TriMesh m = gg::make_grid(1.0, 1.0, 8, 8);
  const gg::MatX3d rest = m.V;
  // An interior vertex pushed most of the way onto its neighbour: slivers around it.
  const int v = nearest_vertex(m, 0.0, 0.0), w = nearest_vertex(m, 0.125, 0.0);
  m.V.row(v) = m.V.row(v) + 0.93 * (m.V.row(w) - m.V.row(v));
  const double before = gg::triangle_min_angles(m.V, m.F).minCoeff();
  ASSERT_LT(before, 5.0);

  gg::MatX3d V = m.V;
  const gg::SliverRelaxResult r = gg::relax_slivers(V, m.F, {.min_angle_deg = 25.0});
  const Eigen::VectorXd after = gg::triangle_min_angles(V, m.F);
  EXPECT_NEAR(r.min_angle_before, before, 1e-9);
  EXPECT_NEAR(r.min_angle_after, after.minCoeff(), 1e-9);
  EXPECT_GT(r.min_angle_after, 25.0);  // a plane leaves room for every triangle to be mended
  EXPECT_EQ(r.faces_below_after, 0);
  EXPECT_GT(r.faces_below_before, 0);
  EXPECT_GT(r.moved_vertices, 0);
  for (int u = 0; u < int(V.rows()); ++u) {
    EXPECT_EQ(V(u, 2), 0.0) << "vertex " << u << " left the plane";
    const bool boundary = std::abs(std::abs(rest(u, 0)) - 0.5) < 1e-12 || std::abs(std::abs(rest(u, 1)) - 0.5) < 1e-12;
    if (boundary) {
      EXPECT_TRUE(V.row(u) == m.V.row(u)) << "boundary vertex " << u << " moved";
    }
  }
  for (int f = 0; f < int(m.F.rows()); ++f) {
    const Eigen::RowVector3d n = (V.row(m.F(f, 1)) - V.row(m.F(f, 0))).cross(V.row(m.F(f, 2)) - V.row(m.F(f, 0)));
    EXPECT_GT(n.z(), 0.0) << "face " << f << " flipped";
  }
}

TEST(RelaxSlivers, BoundaryVerticesSlideAlongTheirBoundary) {
  gg::TriMesh m = gg::make_grid(1.0, 1.0, 8, 8);
  // A bottom-edge vertex slid most of the way to its neighbour along the edge: slivers that
  // only a move along the boundary can mend.
  const int v = nearest_vertex(m, 0.0, -0.5), w = nearest_vertex(m, 0.125, -0.5);
  m.V.row(v) = m.V.row(v) + 0.9 * (m.V.row(w) - m.V.row(v));
  gg::MatX3d V = m.V;
  const gg::SliverRelaxResult r = gg::relax_slivers(V, m.F, {.min_angle_deg = 25.0});
  EXPECT_GT(r.min_angle_after, r.min_angle_before + 10.0);
  EXPECT_NEAR(V(v, 1), -0.5, 1e-12);  // still on the bottom edge
  EXPECT_NE(V(v, 0), m.V(v, 0));      // but moved along it
}

TEST(RelaxSlivers, OnACurvedSurfaceMovesStayTangentialAndNeverLowerTheMinimum) {
  gg::TriMesh m = gg::make_tube(0.3, 1.0, 48, 24);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  // Random moves around the axis and along it (on the tube, to first order): uneven triangles.
  for (int v = 0; v < int(m.V.rows()); ++v) {
    if (std::abs(std::abs(m.V(v, 1)) - 0.5) < 1e-9) continue;  // rims stay
    const double a = std::atan2(m.V(v, 2), m.V(v, 0)) + 0.035 * n(rng);
    m.V(v, 0) = 0.3 * std::cos(a);
    m.V(v, 2) = 0.3 * std::sin(a);
    m.V(v, 1) += 0.012 * n(rng);
  }
  gg::MatX3d V = m.V;
  const gg::SliverRelaxResult r = gg::relax_slivers(V, m.F, {.min_angle_deg = 30.0});
  ASSERT_GT(r.faces_below_before, 20);
  EXPECT_GE(r.min_angle_after, r.min_angle_before);
  EXPECT_LT(r.faces_below_after, r.faces_below_before / 2);
  // Every move lies in the tangent plane of the (jittered) mesh: its radial part is small next to it.
  int moved = 0;
  for (int v = 0; v < int(V.rows()); ++v) {
    const Eigen::RowVector3d d = V.row(v) - m.V.row(v);
    if (d.norm() == 0.0) continue;
    ++moved;
    const Eigen::RowVector3d radial = Eigen::RowVector3d(m.V(v, 0), 0.0, m.V(v, 2)).normalized();
    EXPECT_LT(std::abs(d.dot(radial)), 0.35 * d.norm()) << "vertex " << v;
  }
  EXPECT_EQ(moved, r.moved_vertices);
}

TEST(RelaxSlivers, RefusesBadOptions) {
  gg::TriMesh m = gg::make_grid(1.0, 1.0, 2, 2);
  EXPECT_THROW(gg::relax_slivers(m.V, m.F, {.min_angle_deg = 0.0}), gg::InvalidInputError);
  EXPECT_THROW(gg::relax_slivers(m.V, m.F, {.min_angle_deg = 30.0, .keep_above_deg = 20.0}), gg::InvalidInputError);
  EXPECT_THROW(gg::relax_slivers(m.V, m.F, {.step = 0.0}), gg::InvalidInputError);
}

}  // namespace
