// Local clean-up of badly shaped triangles after a deformation: each vertex of a triangle whose
// smallest angle is below a bound takes the best of a few small moves in its tangent plane (a
// boundary vertex: along its boundary), kept only when it raises the smallest angle around the
// vertex without turning any of its triangles much (no folds, no flips). The surface, its outline
// and its openings stay where they are to first order.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct SliverRelaxOptions {
  double min_angle_deg = 20.0;  // triangles below this smallest angle are relaxed
  int rounds = 12;              // passes over the vertices of such triangles
  double step = 1.0;            // scale of the tried moves (0.03 to 0.5 of the vertex's mean edge length)
  double max_turn_deg = 30.0;   // a move may turn no triangle's normal more than this
  double keep_above_deg = 40.0; // ... nor take a triangle's smallest angle below min(its own, this);
                                // a second stage of `rounds` then lets them go down to min_angle_deg,
                                // a third takes any move that raises the angle around the vertex
};

struct SliverRelaxResult {
  double threshold_deg = 0;      // the options' min_angle_deg (0: no polish ran)
  int moved_vertices = 0;        // distinct vertices that moved
  int faces_below_before = 0;    // triangles below min_angle_deg before and after
  int faces_below_after = 0;
  double min_angle_before = 0;   // smallest angle of the mesh in degrees, before and after
  double min_angle_after = 0;
};

// V #V by 3 (changed in place), F #F by 3. The result never has a smaller minimum angle than the
// input: every accepted move raises the smallest angle of the triangles around the vertex.
SliverRelaxResult relax_slivers(MatX3d& V, const Eigen::Ref<const MatX3i>& F,
                                const SliverRelaxOptions& options = {});

}  // namespace gg
