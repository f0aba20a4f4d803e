// USD in its text form (.usda), written directly (no USD library needed): one Mesh with points,
// faces, vertex normals, UVs (primvars:st, face-varying, indexed) and a UsdPreviewSurface material
// reading the texture file, stage metadata metersPerUnit and upAxis = "Y". The reader parses the
// same subset back (tests, and meshes other tools export in that form).
#pragma once

#include <filesystem>
#include <string>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct UsdaWriteOptions {
  double meters_per_unit = 1.0;
  std::string prim_name = "garment";         // the default prim (an Xform) holding mesh and material
  std::filesystem::path texture_path;        // referenced by the material, relative to the file
};

// Writes the mesh (normals: N per vertex through FN when the mesh has them, written per vertex when
// every vertex has one normal, else face-varying). Written atomically.
void write_usda(const TriMesh& mesh, const std::filesystem::path& path, const UsdaWriteOptions& options = {});

// What read_usda found besides the mesh.
struct UsdaInfo {
  double meters_per_unit = 0.0;  // 0 when the stage does not say
  std::string up_axis;
  std::string texture;           // the UsdUVTexture's inputs:file asset path, if any
  std::string surface_shader;    // info:id of the shader the material's surface connects to
};

// Reads the first Mesh prim: points, faceVertexCounts / faceVertexIndices (polygons are fan
// triangulated), normals (vertex or face-varying) and primvars:st (vertex or face-varying,
// indexed or not). Throws IoError / InvalidInputError naming the file.
TriMesh read_usda(const std::filesystem::path& path, UsdaInfo* info = nullptr);

}  // namespace gg
