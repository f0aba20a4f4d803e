#include "gg/pipeline/garment_files.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/io/image_io.h"
#include "gg/io/obj.h"
#include "gg/io/ply.h"
#include "gg/io/usda.h"

namespace gg {

std::vector<std::string> parse_mesh_formats(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    std::string f = list.substr(start, end - start);
    f.erase(std::remove_if(f.begin(), f.end(), [](unsigned char c) { return std::isspace(c); }), f.end());
    std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (f == "usd") f = "usda";
    if (f != "obj" && f != "glb" && f != "ply" && f != "usda") {
      throw InvalidInputError(fmt::format("--format: unknown mesh format '{}' (expected obj, glb, ply or usda)", f));
    }
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
    start = end + 1;
  }
  return out;
}

GlbWriteOptions garment_glb_options(const ExportMesh& mesh, const GarmentFiles& files) {
  GlbWriteOptions g;
  g.texture = files.texture;
  g.vertex_index = mesh.welded_index;
  g.mesh_extras = files.mesh_extras;
  g.material_name = "garment";
  g.mesh_name = "garment";
  g.scene_name = "garment";
  return g;
}

std::vector<std::string> write_garment_files(const std::filesystem::path& dir, const std::string& stem,
                                             const ExportMesh& mesh, const GarmentFiles& files) {
  std::vector<std::string> written;
  const bool textured = !files.texture.empty() && mesh.mesh.has_uvs();
  if (textured) {
    write_png(files.texture, dir / "texture.png");
    written.push_back("texture.png");
  }
  for (const std::string& f : files.formats) {
    const std::filesystem::path path = dir / (stem + "." + f);
    if (f == "obj") {
      ObjWriteOptions o;
      if (textured) o.texture_path = dir / "texture.png";
      o.object_name = stem;  // the object is "garment" in Blender whatever the file is renamed to
      write_obj(mesh.mesh, path, o);
      written.push_back(stem + ".obj");
      if (std::filesystem::exists(dir / (stem + ".mtl"))) written.push_back(stem + ".mtl");
    } else if (f == "glb") {
      write_glb(mesh.mesh, path, garment_glb_options(mesh, files));
      written.push_back(stem + ".glb");
    } else if (f == "ply") {
      write_ply(mesh.mesh, path);
      written.push_back(stem + ".ply");
    } else if (f == "usda") {
      UsdaWriteOptions u;
      u.meters_per_unit = files.meters_per_unit;
      u.prim_name = "garment";
      if (textured) u.texture_path = "texture.png";
      write_usda(mesh.mesh, path, u);
      written.push_back(stem + ".usda");
    } else {
      throw std::logic_error(fmt::format("write_garment_files: format '{}' was not parsed", f));
    }
  }
  return written;
}

}  // namespace gg
