// The rest-state description of a cloth mesh that the solver and the energies share: its edges with
// rest lengths and area weights, the bending hinges (two triangles around an interior edge) with
// their rest dihedral angles and discrete-shell weights, and the lumped vertex masses.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::sim {

struct ClothModel {
  Eigen::MatrixX2i E;          // #E by 2 unique edges
  Eigen::VectorXd rest_length; // #E rest lengths l0 (m)
  Eigen::VectorXd edge_area;   // #E: a third of the summed areas of the faces around the edge (m^2)
  // Hinges: H(h,0..1) the shared edge a->b as face 1 runs it, H(h,2) = c the opposite vertex in
  // face 1 (a, b, c), H(h,3) = d the opposite vertex in face 2. Only edges with exactly two faces.
  Eigen::MatrixX4i H;
  Eigen::VectorXd rest_angle;   // #H signed dihedral rest angles in (-pi, pi] (0 = flat)
  Eigen::VectorXd hinge_weight; // #H discrete-shell weight 3 |e|^2 / (A_1 + A_2) (dimensionless)
  Eigen::VectorXd mass;         // #V lumped masses (kg): density times a third of adjacent areas
  double median_edge_length = 0;
};

// V: #V by 3 rest positions (m), F: #F by 3 triangles. flat_rest: rest angles 0 instead of the
// angles of V. Degenerate faces get no hinges. Vertices on no face get the mean mass.
ClothModel build_cloth_model(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                             double density, bool flat_rest);

}  // namespace gg::sim
