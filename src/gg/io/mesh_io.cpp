#include "gg/io/mesh_io.h"

#include <cctype>
#include <string>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/io/gltf.h"
#include "gg/io/image_io.h"
#include "gg/io/obj.h"
#include "gg/io/ply.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

TriMesh read_mesh(const fs::path& path) {
  const std::string ext = lower_extension(path);
  TriMesh m;
  if (ext == ".obj") {
    m = read_obj(path);
  } else if (ext == ".ply") {
    m = read_ply(path);
  } else if (ext == ".gltf" || ext == ".glb") {
    m = read_gltf(path);
  } else {
    throw InvalidInputError(
        fmt::format("{}: unknown mesh format '{}' (expected .obj, .ply, .gltf or .glb)",
                    path.string(), path.extension().string()));
  }
  validate(m, path.string());
  return m;
}

void write_mesh(const TriMesh& mesh, const fs::path& path, const MeshWriteOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") {
    ObjWriteOptions o;
    o.write_normals = options.write_normals;
    o.texture_path = options.texture_path;
    if (!options.texture.empty()) {
      fs::path png = path;
      png.replace_extension(".png");
      write_png(options.texture, png);
      o.texture_path = png;
    }
    write_obj(mesh, path, o);
  } else if (ext == ".ply") {
    write_ply(mesh, path);
  } else if (ext == ".glb") {
    GlbWriteOptions o;
    o.texture = options.texture;
    o.texture_path = options.texture_path;
    o.write_normals = options.write_normals;
    write_glb(mesh, path, o);
  } else {
    throw InvalidInputError(fmt::format(
        "{}: cannot write mesh format '{}' (expected .obj, .ply or .glb)", path.string(),
        path.extension().string()));
  }
}

}  // namespace gg
