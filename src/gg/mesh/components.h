// Connected components of a triangle mesh: faces are connected when they share an edge.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/edges.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct Components {
  int count = 0;
  // #F component id per face; components are numbered by their lowest face index.
  Eigen::VectorXi face_component;
  // #V component id per vertex (the lowest id among its faces; -1 for unreferenced vertices).
  Eigen::VectorXi vertex_component;
};

// Face-connected components through shared edges (a vertex alone does not connect two faces).
// num_vertices is #V (vertices that no face references get -1).
Components connected_components(const Eigen::Ref<const MatX3i>& F, const EdgeTopology& topo,
                                int num_vertices);
Components connected_components(const Eigen::Ref<const MatX3i>& F, int num_vertices);

}  // namespace gg
