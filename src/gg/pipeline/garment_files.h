// The garment's mesh files in the formats a user asks for (`--format obj,glb,ply,usda`), written
// from one prepared mesh (gg/pipeline/export_garment.h) so every format carries the same positions,
// normals, UVs and texture.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/io/gltf.h"
#include "gg/pipeline/export_garment.h"

namespace gg {

// "obj,glb" -> {"obj", "glb"}: lower-case, duplicates removed, order kept. Throws
// InvalidInputError naming the unknown entry (known: obj, glb, ply, usda; "usd" means usda).
std::vector<std::string> parse_mesh_formats(const std::string& list);

struct GarmentFiles {
  std::vector<std::string> formats = {"obj", "glb"};
  cv::Mat texture;                 // written as texture.png beside the meshes when not empty
  double meters_per_unit = 1.0;    // the mesh's unit (USD metadata)
  nlohmann::json mesh_extras;      // the GLB mesh's extras
};

// The GLB writer options for a prepared mesh: texture, _GARMENT_VERTEX from the welded index,
// extras, and the names (scene, node and mesh "garment", material "garment").
GlbWriteOptions garment_glb_options(const ExportMesh& mesh, const GarmentFiles& files);

// Writes DIR/<stem>.<format> for each format (+ <stem>.mtl for OBJ, texture.png when textured);
// returns the file names written (relative to dir).
std::vector<std::string> write_garment_files(const std::filesystem::path& dir, const std::string& stem,
                                             const ExportMesh& mesh, const GarmentFiles& files);

}  // namespace gg
