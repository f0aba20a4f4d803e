// Test fixture shared by the texture tests: two parallel sheets facing the camera and away from it.
#pragma once

#include "gg/mesh/primitives.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// A front sheet at z = +0.1 and a back sheet at z = -0.1 (n by n grid cells each), UV halves left
// (front) and right (back).
inline TriMesh two_sheets(int n) {
  const TriMesh a = make_grid(2.0, 2.0, n, n);
  TriMesh m;
  const int nv = a.num_vertices(), nf = a.num_faces();
  m.V.resize(2 * nv, 3);
  m.UV.resize(2 * nv, 2);
  m.F.resize(2 * nf, 3);
  for (int i = 0; i < nv; ++i) {
    m.V.row(i) << a.V(i, 0), a.V(i, 1), 0.1;
    m.V.row(nv + i) << a.V(i, 0), a.V(i, 1), -0.1;
    m.UV.row(i) << 0.49 * a.UV(i, 0), a.UV(i, 1);
    m.UV.row(nv + i) << 0.51 + 0.49 * a.UV(i, 0), a.UV(i, 1);
  }
  for (int f = 0; f < nf; ++f) {
    m.F.row(f) = a.F.row(f);
    m.F.row(nf + f) << a.F(f, 0) + nv, a.F(f, 2) + nv, a.F(f, 1) + nv;
  }
  m.FUV = m.F;
  return m;
}

}  // namespace gg
