// Mesh files by extension: one entry point for every format garmentgen reads and writes
// (.obj, .ply, .gltf, .glb; case-insensitive), so callers never switch on formats themselves.
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Reads a mesh and validates it. An unknown extension throws InvalidInputError
// ("x.stl: unknown mesh format '.stl' (expected .obj, .ply, .gltf or .glb)").
TriMesh read_mesh(const std::filesystem::path& path);

struct MeshWriteOptions {
  // Texture for formats that carry one: an in-memory image (written as <stem>.png beside an
  // OBJ, embedded in a GLB) or an existing image file (referenced by an OBJ, embedded in a GLB).
  cv::Mat texture;
  std::filesystem::path texture_path;
  bool write_normals = true;
};

// Writes a mesh in the format named by the extension (.obj, .ply or .glb; .gltf is read-only).
void write_mesh(const TriMesh& mesh, const std::filesystem::path& path,
                const MeshWriteOptions& options = {});

}  // namespace gg
