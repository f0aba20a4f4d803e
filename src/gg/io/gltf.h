// glTF 2.0 reading (.gltf / .glb, via tinygltf) and binary glTF writing. glTF has a single index
// buffer per vertex, so the writer splits vertices at UV (and normal) seams; that split exists in
// the .glb only — TriMesh keeps separate position / UV / normal index buffers everywhere else.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Reads all triangle primitives of all meshes reachable from the default scene (or from every
// root node), with node transforms applied; TEXCOORD_0 (V flipped to the OBJ convention
// v = 1 - v_gltf), NORMAL, indices of any component type (sequential when absent). Vertices are
// not welded: FUV = FN = F. face_material indexes the glTF materials; texture_path is the base
// colour image's file when it is an external file (empty for embedded images). Throws IoError /
// InvalidInputError naming the file.
TriMesh read_gltf(const std::filesystem::path& path);

// The decoded base colour texture of the first textured material (BGR or BGRA, 8-bit), embedded
// or external; an empty matrix when there is none.
cv::Mat read_gltf_base_color(const std::filesystem::path& path);

struct GlbWriteOptions {
  cv::Mat texture;                   // embedded as PNG when given (BGR/BGRA, OpenCV order)
  std::filesystem::path texture_path;  // else this image file (else mesh.texture_path, if any)
  bool write_normals = true;         // NORMAL when the mesh has normals
  std::string material_name = "garment";
};

// Writes a binary glTF 2.0 file with POSITION (with min/max), NORMAL, TEXCOORD_0 (v_gltf =
// 1 - v), uint32 indices, a double-sided PBR material (metallic 0, roughness 1) and the texture
// embedded in the binary chunk. Written atomically.
void write_glb(const TriMesh& mesh, const std::filesystem::path& path,
               const GlbWriteOptions& options = {});

}  // namespace gg
