// Small meshes several test suites share: irregular enough that symmetric shortcuts in the code
// under test cannot hide an error, small enough for finite differences.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "gg/mesh/primitives.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::test {

// A closed, slightly irregular blob: an icosphere (radius 0.8, 2 subdivisions) bumped by a smooth
// function and squashed along Z.
inline TriMesh blob() {
  TriMesh s = make_icosphere(0.8, 2);
  for (int i = 0; i < s.V.rows(); ++i) {
    const Eigen::RowVector3d p = s.V.row(i);
    s.V.row(i) = p * (1.0 + 0.15 * std::sin(3 * p.x()) * std::cos(2 * p.y())) *
                 Eigen::DiagonalMatrix<double, 3>(1.0, 1.1, 0.7);
  }
  return s;
}

}  // namespace gg::test
