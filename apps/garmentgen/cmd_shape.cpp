#include <functional>
#include <map>
#include <string>

#include "commands.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/garment_shapes.h"

namespace gg::cli {

void register_shape(CLI::App& app) {
  struct Args {
    std::string name, out;
    double edge_length = 0.02;
  };
  auto a = std::make_shared<Args>();
  const std::map<std::string, std::function<TriMesh(double)>> shapes = {
      {"tshirt", [](double e) { return make_tshirt_mesh({.edge_length = e}); }},
      {"trousers", [](double e) { return make_trousers_mesh({.edge_length = e}); }},
      {"skirt", [](double e) { return make_skirt_mesh({.edge_length = e}); }},
      {"dress", [](double e) { return make_dress_mesh({.edge_length = e}); }},
      {"tshirt-dress", [](double e) { return make_tshirt_dress_mesh({.edge_length = e}); }},
      {"tank-top", [](double e) { return make_tank_top_mesh({.edge_length = e}); }},
      {"dress-guide", [](double) { return make_dress_guide_mesh(); }},
      {"tunic-guide", [](double) { return make_tunic_guide_mesh(); }},
  };
  std::string names;
  for (const auto& [n, fn] : shapes) names += (names.empty() ? "" : ", ") + n;
  auto* cmd = app.add_subcommand(
      "shape", "Write a built-in procedural garment template or example guide mesh");
  cmd->add_option("name", a->name, "One of: " + names)->required();
  cmd->add_option("--out", a->out, "Output mesh (.obj, .ply or .glb)")->required();
  cmd->add_option("--edge-length", a->edge_length,
                  "Target edge length in metres (0.0188 gives a ~5.5K-face T-shirt)");
  cmd->callback([a, shapes, names] {
    auto it = shapes.find(a->name);
    if (it == shapes.end()) {
      throw InvalidInputError("unknown shape '" + a->name + "' (known: " + names + ")");
    }
    const TriMesh m = it->second(a->edge_length);
    write_mesh(m, a->out);
    info("shape {}: {} vertices, {} faces -> {}", a->name, m.num_vertices(), m.num_faces(), a->out);
  });
}

}  // namespace gg::cli
