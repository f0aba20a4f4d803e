#include <cstdio>
#include <string>

#include "commands.h"
#include "gg/eval/inspect.h"
#include "gg/io/mesh_io.h"

namespace gg::cli {

void register_inspect(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Summarise a mesh: topology, openings, quality");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("mesh", *path, "Mesh file (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_flag("--json", *json, "Print one JSON object instead of text");
  cmd->callback([path, json] {
    const nlohmann::json report = inspect_mesh(read_mesh(*path));
    const std::string text = *json ? report.dump(2) + "\n" : format_inspect(report);
    std::fputs(text.c_str(), stdout);
  });
}

}  // namespace gg::cli
