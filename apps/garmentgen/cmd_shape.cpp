#include <functional>
#include <map>
#include <string>

#include "commands.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"

namespace gg::cli {
namespace {

// A coarse watertight guide of a sleeveless A-line dress (metres, Y up): the kind of mesh an
// image-to-3D tool produces, openings closed.
TriMesh dress_guide() {
  return make_loft({{0.00, 0.40, 0.28},
                    {0.25, 0.36, 0.25},
                    {0.50, 0.28, 0.19},
                    {0.72, 0.23, 0.155},
                    {0.95, 0.26, 0.165},
                    {1.12, 0.23, 0.13},
                    {1.20, 0.10, 0.07}},
                   48, 6);
}

// A coarse watertight guide of a long, flared tunic with short sleeves: a coarse procedural
// T-shirt stretched below the chest and flared toward the hem, each opening closed by a fan (the
// caps an image-to-3D tool puts over neck, sleeves and hem).
TriMesh tunic_guide() {
  TriMesh m = make_tshirt_mesh({.edge_length = 0.03});
  const double top = m.V.col(1).maxCoeff(), bottom = m.V.col(1).minCoeff();
  const double chest = bottom + 0.55 * (top - bottom);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double y = m.V(v, 1);
    if (y < chest) {
      const double u = (chest - y) / (chest - bottom);  // 0 at the chest, 1 at the hem
      m.V(v, 1) = chest - 1.8 * (chest - y);
      m.V(v, 0) *= 1.0 + 0.35 * u * u;
      m.V(v, 2) *= 1.0 + 0.25 * u * u;
    }
  }
  return close_openings(m);
}

}  // namespace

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
      {"tank-top", [](double e) { return make_tank_top_mesh({.edge_length = e}); }},
      {"dress-guide", [](double) { return dress_guide(); }},
      {"tunic-guide", [](double) { return tunic_guide(); }},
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
