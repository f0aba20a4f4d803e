#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"

namespace gg {
namespace {

struct Case {
  const char* name;
  std::function<TriMesh(const GarmentShapeOptions&)> make;
  int openings;
  double height;
};

class GarmentShapes : public ::testing::TestWithParam<Case> {};

TEST_P(GarmentShapes, HasGarmentTopologyAndGoodTriangles) {
  const Case& c = GetParam();
  GarmentShapeOptions o;
  o.edge_length = 0.03;
  const TriMesh m = c.make(o);
  validate(m, c.name);
  ASSERT_TRUE(m.has_uvs());
  const TopologyReport t = analyze_topology(m.V, m.F);
  EXPECT_EQ(static_cast<int>(t.boundary_loops.size()), c.openings) << c.name;
  EXPECT_EQ(t.components.count, 1);
  EXPECT_TRUE(t.nonmanifold_edges.empty());
  EXPECT_TRUE(t.nonmanifold_vertices.empty());
  EXPECT_TRUE(t.inconsistent_edges.empty());
  EXPECT_TRUE(t.duplicate_vertices.empty());
  EXPECT_TRUE(t.unreferenced_vertices.empty());
  EXPECT_TRUE(t.degenerate_faces.empty());
  EXPECT_EQ(t.euler_characteristic, 2 - c.openings);  // a sphere with `openings` holes
  for (const auto& l : t.boundary_loops) {
    EXPECT_TRUE(l.closed);
    EXPECT_GT(l.area, 0.1 * l.perimeter * l.perimeter / (4 * 3.14159));  // open, not a slit
  }
  const QualityReport q = analyze_quality(m.V, m.F);
  EXPECT_GE(q.min_angle.p01, 25.0) << c.name;
  EXPECT_EQ(q.folded_edges, 0) << c.name;
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  EXPECT_NEAR(hi.y() - lo.y(), c.height, 0.05 * c.height);
  EXPECT_GT(hi.z(), 0.03);  // front and back are apart
  EXPECT_NEAR(hi.z(), -lo.z(), 1e-12);
  // Front faces look towards +Z.
  double nz = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    if (m.face_group(f) != 0) continue;
    nz += (m.V.row(m.F(f, 1)) - m.V.row(m.F(f, 0))).cross(m.V.row(m.F(f, 2)) - m.V.row(m.F(f, 0))).z();
  }
  EXPECT_GT(nz, 0);
  EXPECT_GE(m.UV.minCoeff(), 0.0);
  EXPECT_LE(m.UV.maxCoeff(), 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    All, GarmentShapes,
    ::testing::Values(Case{"tshirt", make_tshirt_mesh, 4, 0.7},
                      Case{"trousers", make_trousers_mesh, 3, 1.0},
                      Case{"skirt", make_skirt_mesh, 2, 0.6},
                      Case{"dress", make_dress_mesh, 4, 1.2},
                      Case{"tshirt_dress", make_tshirt_dress_mesh, 4, 1.05},
                      Case{"tank_top", make_tank_top_mesh, 4, 0.66}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(GarmentShapesResolution, TshirtFaceCountFollowsEdgeLength) {
  GarmentShapeOptions o;
  o.edge_length = 0.0182;  // the 5.5K-face template of the benchmarks
  const TriMesh m = make_tshirt_mesh(o);
  EXPECT_GT(m.num_faces(), 5200);
  EXPECT_LT(m.num_faces(), 5800);
  const TopologyReport t = analyze_topology(m.V, m.F);
  EXPECT_EQ(t.boundary_loops.size(), 4u);
  EXPECT_GE(analyze_quality(m.V, m.F).min_angle.p01, 25.0);
  // Openings: the hem is the largest, then the two sleeves, then the neck.
  std::vector<double> p;
  for (const auto& l : t.boundary_loops) p.push_back(l.perimeter);
  std::sort(p.begin(), p.end());
  EXPECT_GT(p[3], 0.9);        // hem ~ 2 x 0.52 m
  EXPECT_NEAR(p[0], p[1], 0.02 * p[0]);  // the two sleeves
}

TEST(GarmentShapesResolution, Deterministic) {
  const TriMesh a = make_skirt_mesh({});
  const TriMesh b = make_skirt_mesh({});
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
}

TEST(GarmentShapesResolution, RejectsBadEdgeLength) {
  GarmentShapeOptions o;
  o.edge_length = 0.0;
  EXPECT_THROW(make_tshirt_mesh(o), InvalidInputError);
  o.edge_length = 1.0;
  EXPECT_THROW(make_skirt_mesh(o), InvalidInputError);
}

}  // namespace
}  // namespace gg
