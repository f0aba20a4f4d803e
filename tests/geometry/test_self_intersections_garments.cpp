#include <gtest/gtest.h>

#include "gg/geometry/self_intersections.h"
#include "gg/mesh/garment_shapes.h"

namespace gg {
namespace {

TEST(SelfIntersectionsGarments, ProceduralGarmentsAreFree) {
  GarmentShapeOptions o;
  o.edge_length = 0.03;
  EXPECT_EQ(count_self_intersections(make_tshirt_mesh(o).V, make_tshirt_mesh(o).F), 0);
  const TriMesh shapes[] = {make_trousers_mesh(o), make_skirt_mesh(o), make_dress_mesh(o),
                            make_tank_top_mesh(o)};
  for (const TriMesh& m : shapes) EXPECT_EQ(count_self_intersections(m.V, m.F), 0);
}

TEST(SelfIntersectionsGarments, SleevePushedThroughTheBodyIsFound) {
  GarmentShapeOptions o;
  o.edge_length = 0.03;
  TriMesh m = make_tshirt_mesh(o);
  // Fold the right sleeve back across the torso: it now pierces the body.
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 0) > 0.3) m.V(v, 0) = 0.6 - m.V(v, 0), m.V(v, 2) *= 3.0;
  }
  EXPECT_GT(count_self_intersections(m.V, m.F), 0);
}

}  // namespace
}  // namespace gg
