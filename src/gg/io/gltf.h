// glTF 2.0 reading (.gltf / .glb, via tinygltf) and binary glTF writing. glTF has a single index
// buffer per vertex, so the writer splits vertices at UV (and normal) seams; that split exists in
// the .glb only — TriMesh keeps separate position / UV / normal index buffers everywhere else.
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Reads all triangle primitives of all meshes reachable from the default scene (or from every
// root node), with node transforms applied; TEXCOORD_0 (V flipped to the OBJ convention
// v = 1 - v_gltf), NORMAL, indices of any component type (sequential when absent). When every
// primitive carries _GARMENT_VERTEX (as written by write_glb) the vertices are welded by it
// exactly: V has one row per distinct value (in value order; row i is vertex i when the values are
// 0..n-1), F indexes those rows, and UV / N keep the glTF vertices (FUV = FN = the glTF indices).
// Otherwise vertices are not welded: FUV = FN = F. face_material indexes the glTF materials; texture_path is the base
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
  std::string mesh_name = "garment";   // also the node's name
  std::string scene_name = "garment";
  // _GARMENT_VERTEX per glTF vertex: vertex_index(v) for the position v it was split from (#V), or
  // v itself when empty. The attribute is always written (FLOAT, exact below 2^24 vertices).
  Eigen::VectorXi vertex_index;
  nlohmann::json mesh_extras;          // written as the glTF mesh's `extras` when not null
};

// The custom vertex attribute that records which welded vertex a glTF vertex was split from.
inline constexpr const char* kGarmentVertexAttribute = "_GARMENT_VERTEX";

// Writes a binary glTF 2.0 file with POSITION (with min/max), NORMAL, TEXCOORD_0 (v_gltf =
// 1 - v), _GARMENT_VERTEX, uint32 indices, a double-sided PBR material (metallic 0, roughness 1)
// and the texture embedded in the binary chunk; one scene with one node holding one mesh, each
// named (options). Written atomically.
void write_glb(const TriMesh& mesh, const std::filesystem::path& path,
               const GlbWriteOptions& options = {});

}  // namespace gg
