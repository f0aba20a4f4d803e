// Small meshes and displacement fields several test suites share: irregular enough that symmetric shortcuts in the code
// under test cannot hide an error, small enough for finite differences.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "gg/core/rng.h"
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

// A random smooth displacement field over the mesh (affine part plus a low-frequency wave), scaled
// to about unit length per vertex. Per-vertex white noise would make the silhouette zigzag at the
// pixel scale, where the finite differences of a rasterizer are dominated by coverage noise.
inline MatX3d smooth_direction(Rng& rng, const MatX3d& V) {
  Eigen::Matrix3d A;
  Eigen::Vector3d b, c, w;
  for (int i = 0; i < 9; ++i) A.data()[i] = rng.normal();
  for (int i = 0; i < 3; ++i) b[i] = rng.normal(), c[i] = rng.normal(), w[i] = 2.0 * rng.normal();
  MatX3d D(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i).transpose();
    D.row(i) = (A * p + b + c * std::sin(w.dot(p))).transpose();
  }
  return D / D.norm() * std::sqrt(double(V.rows()));
}

}  // namespace gg::test
