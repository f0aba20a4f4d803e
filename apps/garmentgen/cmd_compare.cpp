#include <cstdio>
#include <optional>
#include <string>

#include "commands.h"
#include "gg/eval/compare.h"
#include "gg/io/mesh_io.h"

namespace gg::cli {

void register_compare(CLI::App& app) {
  struct Args {
    std::string result, real, templ, guide;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "compare", "Compare a generated garment with the real garment (quality-bar numbers)");
  cmd->add_option("result", a->result, "Generated garment mesh")->required();
  cmd->add_option("real", a->real, "The real (artist-made) garment it should match")->required();
  cmd->add_option("--template", a->templ, "The undeformed template, as a Chamfer reference");
  cmd->add_option("--guide", a->guide, "The guide mesh, as a Chamfer reference");
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->callback([a] {
    std::optional<TriMesh> templ, guide;
    if (!a->templ.empty()) templ = read_mesh(a->templ);
    if (!a->guide.empty()) guide = read_mesh(a->guide);
    const nlohmann::json r = compare_garments(read_mesh(a->result), read_mesh(a->real), templ, guide);
    const std::string text = a->json ? r.dump(2) + "\n" : format_compare(r);
    std::fputs(text.c_str(), stdout);
  });
}

}  // namespace gg::cli
