// Repacking a UV layout to fill its texture atlas: the UV islands (faces connected through shared
// UV vertices) are scaled to one texel density (each island's UV area proportional to its 3D
// area), optionally turned by 90°, and packed without overlap with a padding in texels.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct PackUvOptions {
  int atlas_size = 1024;  // texels per side of the (square) atlas the UVs are for
  int padding = 8;        // at least this many texels between two islands, half of it at the border
  bool allow_rotation = true;  // islands may turn by 90° when that packs tighter
};

struct PackedIsland {
  double scale = 0.0;     // new UV length / template UV length (one per island: shapes are kept)
  bool rotated = false;   // turned by 90° counter-clockwise
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // new UV of the island's rotated UV minimum
};

struct PackedUvs {
  MatX2d UV;                         // #UV by 2: the new coordinates, indexed by FUV as before
  Eigen::VectorXi face_island;       // #F island id per face
  std::vector<PackedIsland> islands;
  double texels_per_metre = 0.0;     // the uniform density: atlas texels per metre of surface
  double coverage_before = 0.0;      // UV area / atlas area of the input layout (overlaps twice)
  double coverage_after = 0.0;       // the same for the packed layout
};

// Packs the islands of (UV, FUV) into [0, 1]² for an atlas of options.atlas_size texels.
// V (#V by 3) / F (#F by 3): positions and faces, giving each island's 3D area (any unit: only
// ratios matter); UV (#UV by 2) / FUV (#F by 3). Every island keeps its shape (a similarity:
// uniform scale, an optional 90° turn, a translation) and all islands get the same texels per 3D
// length. Packing: each island is rasterised conservatively into texel cells, dilated by half the
// padding, and dropped skyline-fashion onto the atlas at the column that keeps the packing lowest
// (island by island, largest first; both orientations tried); the density is the largest that
// fits, found by bisection. UV vertices that no face references keep their coordinates; an island
// with no area in UV or in 3D shrinks to a point. Throws InvalidInputError for a mesh without UVs
// or without area, or a padding that leaves no room for the islands.
PackedUvs pack_uv_islands(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          const Eigen::Ref<const MatX2d>& UV, const Eigen::Ref<const MatX3i>& FUV,
                          const PackUvOptions& options = {});

}  // namespace gg
