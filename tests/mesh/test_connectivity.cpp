// The one connectivity object: edges, faces around edges, neighbours and opposite vertices across
// edges, vertex neighbours, and both kinds of components.
#include <gtest/gtest.h>

#include <set>

#include "gg/core/errors.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/primitives.h"

namespace {

using gg::MatX3i;

TEST(Connectivity, EdgesFacesAndOppositeVerticesOfTwoTriangles) {
  MatX3i F(2, 3);
  F << 0, 1, 2, 2, 1, 3;
  const gg::Connectivity c = gg::build_connectivity(F);
  EXPECT_EQ(c.num_vertices, 4);
  ASSERT_EQ(c.num_edges(), 5);
  // Sorted edges (0,1) (0,2) (1,2) (1,3) (2,3); the shared one has both faces.
  EXPECT_EQ(c.E(2, 0), 1);
  EXPECT_EQ(c.E(2, 1), 2);
  EXPECT_EQ(c.num_edge_faces(2), 2);
  EXPECT_EQ(c.FE(0, 1), 2);
  EXPECT_EQ(c.FE(1, 0), 2);
  EXPECT_TRUE(c.runs_forward(F, 2, 0, 1));   // face 0 runs 1 -> 2
  EXPECT_FALSE(c.runs_forward(F, 2, 1, 0));  // face 1 runs 2 -> 1
  EXPECT_EQ(c.opposite(0, 1), 3);  // edge 1-2 of face 0 borders face 1, whose third vertex is 3
  EXPECT_EQ(c.opposite(1, 0), 0);
  EXPECT_EQ(c.adjacent(0, 1), 1);
  EXPECT_EQ(c.adjacent(1, 0), 0);
  for (auto [f, k] : {std::pair{0, 0}, {0, 2}, {1, 1}, {1, 2}}) {
    EXPECT_EQ(c.opposite(f, k), -1);
    EXPECT_EQ(c.adjacent(f, k), -1);
  }
  // Vertex neighbours: 1 and 2 see everyone else, 0 and 3 two each.
  auto nbrs = [&](int v) {
    return std::set<int>(c.neighbors.begin() + c.neighbor_start[v], c.neighbors.begin() + c.neighbor_start[v + 1]);
  };
  EXPECT_EQ(nbrs(0), (std::set<int>{1, 2}));
  EXPECT_EQ(nbrs(1), (std::set<int>{0, 2, 3}));
  EXPECT_EQ(nbrs(3), (std::set<int>{1, 2}));
}

TEST(Connectivity, NonManifoldEdgesHaveNoOppositeVertex) {
  MatX3i F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;  // three faces on edge 0-1
  const gg::Connectivity c = gg::build_connectivity(F, 6);
  EXPECT_EQ(c.num_vertices, 6);
  for (int f = 0; f < 3; ++f) EXPECT_EQ(c.opposite(f, 0), -1);
  EXPECT_EQ(c.edge_components.count, 1);
  EXPECT_EQ(c.edge_components.vertex_component(5), -1);  // unreferenced
}

// Two panels that touch at one vertex only: two pieces for a tailor (edge components), one system
// for a Laplacian (vertex components); separate sheets are separate under both.
TEST(Connectivity, EdgeAndVertexComponentsDifferAtABowTie) {
  MatX3i F(4, 3);
  F << 0, 1, 2, 0, 3, 4,   // bow tie at vertex 0
       5, 6, 7, 5, 7, 8;   // a separate quad
  const gg::Connectivity c = gg::build_connectivity(F);
  EXPECT_EQ(c.edge_components.count, 3);
  EXPECT_EQ(c.vertex_components.count, 2);
  EXPECT_EQ(c.edge_components.face_component(0), 0);
  EXPECT_EQ(c.edge_components.face_component(1), 1);
  EXPECT_EQ(c.edge_components.face_component(2), 2);
  EXPECT_EQ(c.vertex_components.face_component(1), 0);
  EXPECT_EQ(c.vertex_components.face_component(3), 1);
  EXPECT_EQ(c.edge_components.vertex_component(0), 0);  // the lowest id among its faces
  EXPECT_EQ(c.vertex_components.vertex_component(4), 0);
  EXPECT_EQ(c.vertex_components.vertex_component(8), 1);
}

TEST(Connectivity, ClosedMeshEveryEdgeHasTwoFacesAndOpposites) {
  const gg::TriMesh s = gg::make_icosphere(1.0, 2);
  const gg::Connectivity c = gg::build_connectivity(s.F, int(s.V.rows()));
  EXPECT_EQ(c.num_vertices - c.num_edges() + c.num_faces(), 2);
  for (int e = 0; e < c.num_edges(); ++e) EXPECT_EQ(c.num_edge_faces(e), 2);
  for (int f = 0; f < c.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = c.adjacent(f, k), o = c.opposite(f, k);
      ASSERT_GE(g, 0);
      // The opposite vertex is the corner of g that is not on the shared edge.
      const int a = s.F(f, k), b = s.F(f, (k + 1) % 3);
      int found = 0;
      for (int j = 0; j < 3; ++j) found += s.F(g, j) == o && o != a && o != b;
      EXPECT_EQ(found, 1);
    }
  EXPECT_EQ(int(c.neighbors.size()), 2 * c.num_edges());
  EXPECT_THROW(gg::build_connectivity(s.F, 3), gg::InvalidInputError);
}

}  // namespace
