// Small meshes for the simulator tests: horizontal sheets and boxes.
#pragma once

#include "gg/mesh/primitives.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::sim::test {

// A size by size sheet in the horizontal plane y = height, n by n cells, centred on x = z = 0,
// normals up.
inline TriMesh horizontal_sheet(double size, int n, double height) {
  TriMesh m = make_grid(size, size, n, n);
  for (int i = 0; i < m.V.rows(); ++i) {
    const double x = m.V(i, 0), y = m.V(i, 1);
    m.V.row(i) << x, height, -y;
  }
  return m;
}

// An axis-aligned box [lo, hi] as 12 outward-facing triangles.
inline TriMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()),
        ((i & 4) ? hi.z() : lo.z());
  }
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return m;
}

}  // namespace gg::sim::test
