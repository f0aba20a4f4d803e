// Area-weighted random samples on a triangle mesh, kept as (face, barycentric) pairs so that a loss
// on the sample points can send its gradient back to the vertices: p = sum_k b_k V(F(f,k)).
#pragma once

#include <Eigen/Core>

#include "gg/core/rng.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct SurfaceSamples {
  Eigen::VectorXi face;  // #n   face index of each sample
  MatX3d bary;           // #n by 3 barycentric coordinates (non-negative, rows sum to 1)
  MatX3d points;         // #n by 3 positions sum_k bary(i,k) * V(F(face(i),k))

  int size() const { return static_cast<int>(face.size()); }
};

// Draws n samples uniformly with respect to surface area (each face with probability proportional
// to its area, uniform inside the face). The samples come out ordered by face index, which keeps
// neighbouring samples close in memory and speeds up nearest-neighbour queries on them. The same
// Rng state gives the same samples. Degenerate (zero-area) faces are never sampled.
//
// Inputs:  V #V by 3, F #F by 3, n >= 0.
// Throws InvalidInputError("sample_surface: ...") when n < 0, a face index is out of range, or
// n > 0 and the mesh has zero total area.
SurfaceSamples sample_surface(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                              int n, Rng& rng);

// Positions of fixed (face, bary) samples on a mesh with the same F but new positions V:
// returns #n by 3 points. Used to move samples with the mesh (e.g. in finite-difference checks).
MatX3d sample_points(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                     const Eigen::Ref<const Eigen::VectorXi>& face,
                     const Eigen::Ref<const MatX3d>& bary);

// Chain rule from sample points to vertices: adds sum over samples of bary(i,k) * dE_dP(i) to
// dE_dV(F(face(i),k)). dE_dP is #n by 3; dE_dV must already be #V by 3 (it is accumulated into).
// Sequential, so the sum is deterministic.
void scatter_sample_gradient(const Eigen::Ref<const MatX3i>& F,
                             const Eigen::Ref<const Eigen::VectorXi>& face,
                             const Eigen::Ref<const MatX3d>& bary,
                             const Eigen::Ref<const MatX3d>& dE_dP, MatX3d& dE_dV);

}  // namespace gg
