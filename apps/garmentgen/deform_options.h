// The deformation options shared by `deform` and `generate`: a JSON config file and single
// overrides on top of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gg/core/errors.h"
#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "model_options.h"
#include "validators.h"

namespace gg::cli {

struct DeformCliOptions {
  std::string config;
  int iterations = -1;
  long long seed = -1;
  std::vector<std::string> weights;
  std::string embed_model;
  int embed_every = 0;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--config", config, "JSON deformation config (iterations, learning_rate, weights, ...)");
    cmd->add_option("--iterations", iterations, "Number of iterations (overrides the config)")
        ->check(non_negative_integer());
    cmd->add_option("--seed", seed, "Random seed >= 0 (overrides the config)")->check(non_negative_integer());
    cmd->add_option("--weight", weights,
                    "Loss weight NAME=VALUE (cd, cdrev, lap, triag, jac, open, repel, 2d, sil, embed, conf); "
                    "repeatable")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
              DeformConfig probe;
              try {
                set_weight(probe, text);
              } catch (const std::exception& e) {
                std::string m = e.what();  // CLI11 puts "--weight: " in front already
                if (m.rfind("--weight", 0) == 0) m.erase(0, m.find_first_not_of(": ", 8));
                return m;
              }
              return {};
            },
            "NAME=VALUE"));
    auto* model = cmd->add_option("--embed-model", embed_model,
                                  "TorchScript image encoder for the embedding loss 'embed' (weight 4 unless "
                                  "--weight embed=...; needs LibTorch; docs/MODELS.md)");
    cmd->add_option("--embed-every", embed_every,
                    "Evaluate the embedding loss every N iterations only (skipped in between)")
        ->check(CLI::Range(1, 1000000))
        ->needs(model);
  }

  // `base` with the config file's keys, then the single overrides, applied. With --embed-model
  // the 'embed' weight starts at the paper's 4. A positive 'embed' weight without a model, or a
  // model whose weight ends up 0, is a UsageError.
  DeformConfig resolve(DeformConfig base) const {
    if (!embed_model.empty()) base.weights["embed"] = 4.0;
    DeformConfig c = config.empty() ? std::move(base) : load_deform_config(config, std::move(base));
    if (iterations >= 0) c.iterations = iterations;
    if (seed >= 0) c.seed = static_cast<std::uint64_t>(seed);
    for (const std::string& w : weights) set_weight(c, w);
    if (embed_every > 0) c.embed_every = embed_every;
    if (embed_model.empty() && c.weight("embed") > 0.0) {
      bool from_option = false;
      for (const std::string& w : weights) from_option = from_option || w.rfind("embed=", 0) == 0;
      throw UsageError((from_option ? std::string("--weight") : config) +
                       ": weight 'embed' needs an image-encoder model (--embed-model FILE.pt)");
    }
    if (!embed_model.empty() && c.weight("embed") <= 0.0)
      throw UsageError("--embed-model: the weight 'embed' is 0, so the model would not be used");
    return c;
  }

  // The embedding term of --embed-model (loaded and checked now), or none.
  TermFactory extra_terms() const {
    if (embed_model.empty()) return {};
    return load_embedding_terms(embed_model);
  }
};

}  // namespace gg::cli
