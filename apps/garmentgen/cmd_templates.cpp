#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/templates/garment_library.h"
#include "validators.h"

namespace gg::cli {
namespace {

using namespace gg::templates;

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

ParameterValues parse_params(const std::vector<std::string>& items) {
  ParameterValues v;
  for (const std::string& it : items) {
    const auto eq = it.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--param " + it + ": expected NAME=VALUE (cm)");
    const std::string k = it.substr(0, eq), val = it.substr(eq + 1);
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(val, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != val.size()) throw UsageError("--param " + it + ": '" + val + "' is not a number");
    v[k] = x;
  }
  return v;
}

// A library garment by name, or a pattern JSON file (parameters do not apply to files). For a
// library garment, `sew` (when given) gets its rest-shape rounding and its body proxy; a pattern
// file is relaxed without a proxy (its placement is its own).
Pattern pattern_for(const std::string& name, const ParameterValues& params, SewOptions* sew) {
  if (const GarmentKind* k = find_garment(name)) {
    if (sew) {
      sew->rest = k->rest;
      if (k->proxy) sew->relax.body = k->proxy(resolve_parameters(*k, params));
    }
    return make_pattern(*k, params);
  }
  if (lower_ext(name) == ".json") {
    if (!params.empty()) throw UsageError("--param: parameters apply to library garments, not to pattern files");
    check_regular_file(name);
    return read_pattern(name);
  }
  std::string list;
  for (const GarmentKind& k : garment_library()) list += (list.empty() ? "" : ", ") + k.name;
  throw UsageError("unknown garment '" + name + "' (library: " + list + "; or a pattern .json file)");
}

}  // namespace

void register_templates(CLI::App& app) {
  auto* cmd = app.add_subcommand("templates", "The parametric template library: list, make a template, draw a pattern");
  cmd->require_subcommand(1);

  auto* list = cmd->add_subcommand("list", "List the library's garments with their parameters");
  auto json_out = std::make_shared<bool>(false);
  list->add_flag("--json", *json_out, "Print a JSON array");
  list->callback([json_out] {
    nlohmann::json arr = nlohmann::json::array();
    std::string text;
    for (const GarmentKind& k : garment_library()) {
      nlohmann::json params = nlohmann::json::array();
      text += fmt::format("{:<18} {:<9} {} openings  {}\n", k.name, k.kind, k.openings, k.description);
      for (const GarmentParameter& p : k.parameters) {
        params.push_back({{"name", p.name}, {"default", p.value}, {"min", p.min}, {"max", p.max},
                          {"unit", p.name.find("angle") != std::string::npos ? "deg" : "cm"},
                          {"description", p.description}});
        text += fmt::format("    {:<15} {:>6g}  [{:g}, {:g}]  {}\n", p.name, p.value, p.min, p.max, p.description);
      }
      arr.push_back({{"name", k.name}, {"kind", k.kind}, {"description", k.description},
                     {"openings", k.openings}, {"parameters", params}});
    }
    std::fputs(*json_out ? (arr.dump(2) + "\n").c_str() : text.c_str(), stdout);
  });

  struct MakeArgs {
    std::string name, out;
    std::vector<std::string> params;
    double particle_distance = 2.0;
  };
  auto m = std::make_shared<MakeArgs>();
  auto* make = cmd->add_subcommand("make", "Sew a library garment (or a pattern .json) into a template mesh");
  make->add_option("name", m->name, "Garment name (templates list) or pattern JSON file")->required();
  make->add_option("--param", m->params, "NAME=VALUE in cm (repeatable; ranges in templates list)");
  make->add_option("--particle-distance", m->particle_distance, "Target edge length in cm (0.5..10, default 2)")
      ->check(positive_finite());
  make->add_option("--out", m->out, "Output mesh (.obj or .glb; .ply has no UVs)")->required();
  make->callback([m] {
    const std::string ext = lower_ext(m->out);
    if (ext != ".obj" && ext != ".glb" && ext != ".gltf" && ext != ".ply")
      throw UsageError("--out " + m->out + ": expected a .obj or .glb file");
    if (!(m->particle_distance >= 0.5 && m->particle_distance <= 10))
      throw UsageError("--particle-distance: must be in [0.5, 10] cm");
    SewOptions o;
    o.mesh.particle_distance = m->particle_distance;
    const Pattern pat = pattern_for(m->name, parse_params(m->params), &o);
    const SewnGarment g = with_source(m->name, [&] { return sew_pattern(pat, o); });
    write_mesh(g.mesh, m->out);
    info("templates make {}: {} vertices, {} faces, {} panels, {} openings -> {}", m->name, g.mesh.num_vertices(),
         g.mesh.num_faces(), g.mesh.group_names.size(), boundary_loops(g.mesh.V, g.mesh.F).size(), m->out);
  });

  auto pa = std::make_shared<MakeArgs>();
  auto* pattern = cmd->add_subcommand("pattern", "Write a garment's 2D sewing pattern as SVG or JSON");
  pattern->add_option("name", pa->name, "Garment name (templates list) or pattern JSON file")->required();
  pattern->add_option("--param", pa->params, "NAME=VALUE in cm (repeatable)");
  pattern->add_option("--out", pa->out, "Output file (.svg or .json)")->required();
  pattern->callback([pa] {
    const std::string ext = lower_ext(pa->out);
    if (ext != ".svg" && ext != ".json") throw UsageError("--out " + pa->out + ": expected a .svg or .json file");
    const Pattern pat = pattern_for(pa->name, parse_params(pa->params), nullptr);
    write_text_file(pa->out, ext == ".svg" ? pattern_to_svg(pat) : pattern_to_json(pat).dump(2) + "\n");
    info("templates pattern {}: {} panels, {} stitches -> {}", pa->name, pat.panels.size(), pat.stitches.size(), pa->out);
  });
}

}  // namespace gg::cli
