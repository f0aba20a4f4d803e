// Texel geometry: which atlas texels a mesh's UV layout covers, and for each covered texel its
// face, barycentrics, 3D point and (smooth) normal. Everything else in the atlas is gutter.
// Atlas convention (OBJ / glTF after its flip): texel (x, y), row 0 at the top, has its centre at
// u = (x + 0.5) / size, v = 1 - (y + 0.5) / size.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct TexelGeometry {
  int size = 0;                   // atlas width = height
  std::vector<int> face;          // size*size: face whose UV triangle holds the texel centre, -1 gutter
  std::vector<int> texels;        // indices (y * size + x) of the covered texels, in row order
  MatX3d point;                   // #texels by 3 surface points (row k belongs to texels[k])
  MatX3d normal;                  // #texels by 3 unit normals (interpolated area-weighted vertex normals)
  MatX3d bary;                    // #texels by 3 barycentrics of the face's corners
};

// Rasterises the UV triangles (mesh.UV / mesh.FUV) into a size x size atlas. Overlapping UV
// triangles: the last face wins. Throws InvalidInputError when the mesh has no UVs or size < 1.
TexelGeometry compute_texel_geometry(const TriMesh& mesh, int size);

}  // namespace gg
