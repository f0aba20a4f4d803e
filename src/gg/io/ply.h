// Stanford PLY reading (ASCII and binary, either byte order) and writing (binary little-endian).
// The reader is hand-written and treats the file as untrusted: every count and index is checked
// against the bytes actually present before anything is allocated or read.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Reads vertex x y z (+ optional nx ny nz and u v / s t / texture_u texture_v), face
// vertex_indices lists of any integer type (polygons fan-triangulated in file order) and optional
// per-corner face texcoord lists. Per-vertex attributes share the position indices (FUV = FN = F).
// Throws IoError (cannot read) or InvalidInputError (bad header, truncated body, bad counts,
// out-of-range indices, no faces); messages start with the file path.
TriMesh read_ply(const std::filesystem::path& path);

// Parses PLY bytes held in memory; `source` names them in error messages.
TriMesh read_ply_from_memory(std::string_view bytes, const std::string& source);

// Writes binary little-endian PLY: double positions, int triangle lists, and per-vertex u v when
// every vertex has a single UV (no UV seams). Written atomically.
void write_ply(const TriMesh& mesh, const std::filesystem::path& path);

}  // namespace gg
