#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "gg/core/log.h"
#include "gg/deform/deform.h"
#include "gg/eval/deform_report.h"
#include "gg/io/mesh_io.h"

namespace gg::cli {

void register_deform(CLI::App& app) {
  struct Args {
    std::string templ, guide, out, config;
    int iterations = -1;
    long long seed = -1;
    std::vector<std::string> weights;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "deform", "Deform a template toward a coarse watertight guide mesh (Jacobians + Poisson)");
  cmd->add_option("--template", a->templ, "Template mesh (.obj/.ply/.gltf/.glb)")->required();
  cmd->add_option("--guide", a->guide, "Guide mesh, watertight and coarse")->required();
  cmd->add_option("--out", a->out, "Output directory")->required();
  cmd->add_option("--config", a->config, "JSON config (iterations, learning_rate, weights, ...)");
  cmd->add_option("--iterations", a->iterations, "Number of iterations (overrides the config)");
  cmd->add_option("--seed", a->seed, "Random seed (overrides the config)");
  cmd->add_option("--weight", a->weights,
                  "Loss weight NAME=VALUE (cd, cdrev, lap, triag, jac, open, 2d, sil, embed); "
                  "repeatable");
  cmd->callback([a] {
    DeformConfig config = a->config.empty() ? DeformConfig{} : load_deform_config(a->config);
    if (a->iterations >= 0) config.iterations = a->iterations;
    if (a->seed >= 0) config.seed = static_cast<std::uint64_t>(a->seed);
    for (const std::string& w : a->weights) set_weight(config, w);
    const TriMesh templ = read_mesh(a->templ);
    const TriMesh guide = read_mesh(a->guide);
    const DeformResult r = deform_to_guide(templ, guide, config);
    write_deform_outputs(a->out, templ, guide, r, config,
                         {{"template_file", a->templ}, {"guide_file", a->guide}});
    info("deform: {}; results in {}", r.stop_reason, a->out);
  });
}

}  // namespace gg::cli
