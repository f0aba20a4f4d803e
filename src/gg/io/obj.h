// Wavefront OBJ (+ MTL) reading and writing. Element order is kept exactly: vertices, texture
// coordinates, normals and faces come back in file order, so a template's indices survive a
// read-write round trip. Polygons are fan-triangulated in file order.
#pragma once

#include <filesystem>
#include <string>
#include <string>
#include <string_view>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Reads an OBJ file. UVs and normals keep their own index buffers (FUV, FN); `g`/`o` become
// face_group, `usemtl` face_material, the first map_Kd of the material library texture_path
// (resolved relative to the .mtl). A missing or unreadable .mtl only produces a warning.
// Throws IoError (cannot read) or InvalidInputError (not OBJ text, bad numbers, NaN/Inf,
// out-of-range indices, no faces); messages start with the file path.
TriMesh read_obj(const std::filesystem::path& path);

// Parses OBJ text held in memory. `source` names it in error messages; material libraries are
// looked up in `mtl_dir`, or not at all when it is empty.
TriMesh read_obj_from_memory(std::string_view text, const std::string& source,
                             const std::filesystem::path& mtl_dir = {});

struct ObjWriteOptions {
  // Texture referenced by the .mtl (map_Kd, written relative to the OBJ); overrides
  // mesh.texture_path. The image itself is not copied.
  std::filesystem::path texture_path;
  bool write_uvs = true;
  bool write_normals = true;
  // Written as `o NAME` before the faces (the object's name in Blender and other importers, which
  // otherwise take the file name); empty: no `o` line.
  std::string object_name;
};

// Writes v / vt / vn / f (1-based v/vt/vn) in the mesh's order with round-trip precision, plus
// `<stem>.mtl` beside it when the mesh has materials or a texture. Both files are written
// atomically. With normals the faces are in smoothing group 1 (`s 1`): importers such as
// Blender's shade a face flat unless it is in a smoothing group, whatever its `vn`.
void write_obj(const TriMesh& mesh, const std::filesystem::path& path,
               const ObjWriteOptions& options = {});

}  // namespace gg
