// Relaxing a sewn garment's rest shape in the cloth simulator (gg/sim): the edges are pulled to
// their lengths in the 2D pattern (the UV layout), so the rounded-out seams stop distorting the
// triangles, around a body-sized proxy that grows inside it and pushes front and back apart to a
// body's depth and sleeves and legs into tubes around arms and legs.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/templates/body_proxy.h"

namespace gg::templates {

struct RelaxOptions {
  int frames = 24;           // simulated frames (1/24 s each); 0: no relaxation
  double air_damping = 8.0;  // 1/s, strong: the relaxation should settle, not swing
  // 1/(N m), gg::sim::ClothParams. Stiff against the bending rest angles of the rounded shape:
  // with the simulator's soft default (2e5) the seam corners, pulled to their pattern lengths,
  // buckle into self-intersections; with 1 they keep their roundness and the triangles relax.
  double bend_compliance = 1.0;
  int substeps = 20;
  // The body-sized proxy (garment frame: the flat placement, cm), none for a plain relaxation.
  // It starts eroded (its distance offset inward until the garment is outside it, at most
  // max_inset m) and grows back to full size over the first grow_frames frames, pushing every
  // vertex it reaches outward (the drape driver's dressing phase); the remaining frames settle.
  std::optional<BodyProxy> body;
  int grow_frames = 16;
  double max_inset = 0.2;
  double sdf_cell = 0.012;  // m, the proxy's distance grid
};

// #E pattern rest lengths (m) of `edges` (#E by 2 vertex indices of the welded mesh): each edge's
// length in the UV layout divided by uv_scale (UV units per cm), averaged over the faces on either
// side (the two panels of a seam). Throws InvalidInputError when the mesh has no UVs or an edge is
// on no face.
Eigen::VectorXd pattern_rest_lengths(const TriMesh& mesh, const Eigen::MatrixX2i& edges, double uv_scale);

// Mean relative deviation |l - l_pattern| / l_pattern of the mesh's edges from the pattern.
double pattern_strain(const TriMesh& mesh, double uv_scale);

// The garment (metres, welded, UVs from its pattern at uv_scale UV units per cm) relaxed for
// options.frames frames without gravity, with the pattern's rest lengths, its own bending rest
// angles, self-collision and, when options.body is set, the growing body proxy as a collider. Returns the relaxed #V by 3 positions: the last state, checked every
// 4 frames, with no more self-intersections than the input had. Where a panel is only a triangle
// or two wide (a band collar's ends at coarse particle distances) the seam between its halves
// may end as a crease (adjacent faces at more than 90 degrees), as a sewn collar's end does.
MatX3d relax_garment(const TriMesh& mesh, double uv_scale, const RelaxOptions& options = {});

}  // namespace gg::templates
