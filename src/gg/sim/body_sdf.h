// Signed distance to a static body, sampled once on a regular grid and read back by trilinear
// interpolation (value and gradient), so each collision query per vertex and substep costs a few
// dozen flops. The sign comes from angle-weighted pseudonormals at the closest point (exact for
// closed, consistently oriented meshes).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::sim {

struct BodySdfOptions {
  double cell = 0.008;    // m, grid spacing
  int padding_cells = 6;  // cells of margin around the bounding box
  // Points farther than this many cells from the surface take their value from a grid 4 times
  // coarser (trilinear), which saves most of the exact closest-point queries.
  double exact_band_cells = 3;
};

class BodySdf {
 public:
  BodySdf() = default;
  // V: #V by 3 body positions (m), F: #F by 3 triangles (outward normals).
  BodySdf(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
          const BodySdfOptions& options = {});

  // A body given by a signed distance function instead of a mesh (field(p): m, negative inside;
  // about the Euclidean distance near the surface), sampled at `cell` over the box [lo, hi]
  // grown by options.padding_cells cells. Throws InvalidInputError for an empty box or cell <= 0.
  static BodySdf from_field(const std::function<double(const Eigen::Vector3d&)>& field,
                            const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                            const BodySdfOptions& options = {});

  bool empty() const { return values_.empty(); }
  // Signed distance (m, negative inside) at p; outside the grid the distance to the grid box is
  // added to the value at the nearest grid point. grad (optional): its gradient.
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* grad = nullptr) const;
  double cell_size() const { return h_; }

 private:
  // Sets the grid (spacing, origin, dims) over the box [lo, hi] grown by padding_cells.
  void place_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const BodySdfOptions& options);

  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double h_ = 0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();  // grid points per axis
  std::vector<float> values_;                       // x fastest
};

// Exact signed distance from p to (V, F) by brute force over the faces, with the same sign rule
// (for tests and small meshes).
double signed_distance_brute_force(const Eigen::Ref<const MatX3d>& V,
                                   const Eigen::Ref<const MatX3i>& F, const Eigen::Vector3d& p);

}  // namespace gg::sim
