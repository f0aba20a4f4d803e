#include <gtest/gtest.h>

#include "gg/geometry/self_intersections.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"
#include "gg/templates/garment_library.h"

namespace {
using namespace gg::templates;

TEST(Library, Probe) {
  for (const GarmentKind& k : garment_library()) {
    const SewnGarment g = make_garment(k, {}, 3.0);
    const auto& m = g.mesh;
    const auto loops = gg::boundary_loops(m.V, m.F);
    const auto q = gg::analyze_quality(m.V, m.F);
    const int si = gg::count_self_intersections(m.V, m.F);
    std::printf("%-20s V %5d F %5d loops %zu p01 %.1f min %.1f si %d folded %d h %.2f w %.2f\n", k.name.c_str(),
                m.num_vertices(), m.num_faces(), loops.size(), q.min_angle.p01, q.min_angle.min, si, q.folded_edges,
                m.V.col(1).maxCoeff(), m.V.col(0).maxCoeff() - m.V.col(0).minCoeff());
  }
}

}  // namespace
