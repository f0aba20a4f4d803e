// garmentgen evaluate: the 36-view evaluation protocol (gg/pipeline/evaluate.h) on one result or
// a folder of results.
#include <cstdio>
#include <string>

#include "commands.h"
#include "model_options.h"
#include "validators.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/pipeline/evaluate.h"

namespace gg::cli {

void register_evaluate(CLI::App& app) {
  struct Args {
    EvaluateOptions o;
    std::string result, guide, target, image, clip_model, lpips_model, out;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "evaluate", "36-view evaluation of a result (or a folder of results) against its guide and/or the real garment");
  cmd->add_option("--result", a->result, "A generate/deform output folder, a folder of them, or a mesh")->required();
  cmd->add_option("--guide", a->guide, "Guide mesh (default for a result folder: its guide.obj)");
  cmd->add_option("--target", a->target, "The real garment the result should match");
  cmd->add_option("--image", a->image, "The input picture, for --clip-model (default for a result folder: its input.png)");
  cmd->add_option("--clip-model", a->clip_model, "TorchScript image encoder: CLIP similarity of the textured renders to the input picture (needs LibTorch; docs/MODELS.md)");
  cmd->add_option("--lpips-model", a->lpips_model, "TorchScript LPIPS-style network: perceptual distance of result and guide renders (needs LibTorch; docs/MODELS.md)");
  cmd->add_option("--view-size", a->o.view_size, "Pixels per view, 64..2048")->capture_default_str()->check(CLI::Range(64, 2048));
  cmd->add_option("--samples", a->o.samples, "Chamfer surface samples per mesh")->capture_default_str()->check(CLI::Range(100, 10000000));
  cmd->add_option("--out", a->out, "Output directory")->required()->check(non_empty());
  cmd->add_flag("--json", a->json, "Print the summary as one JSON object instead of the table");
  cmd->callback([a] {
    if (!a->image.empty() && a->clip_model.empty()) throw UsageError("--image: only used by --clip-model");
    EvaluateOptions o = a->o;
    o.result = a->result;
    o.guide = a->guide;
    o.target = a->target;
    o.out = a->out;
    o.image = a->image;
    // Models are loaded and checked before any work: a bad file fails with no output.
    if (!a->clip_model.empty() || !a->lpips_model.empty())
      o.picture_metrics = load_picture_metrics(a->clip_model, a->lpips_model);
    const nlohmann::json s = evaluate_results(o);
    const std::string text = a->json ? s.dump(2) + "\n" : format_evaluation_table(s);
    if (a->json || verbosity() != Verbosity::kQuiet) std::fputs(text.c_str(), stdout);
    info("evaluate: results in {} (open index.html)", a->out);
  });
}

}  // namespace gg::cli
