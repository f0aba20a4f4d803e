// The deformation options shared by `deform` and `generate`: a JSON config file and single
// overrides on top of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gg/deform/deform_config.h"
#include "validators.h"

namespace gg::cli {

struct DeformCliOptions {
  std::string config;
  int iterations = -1;
  long long seed = -1;
  std::vector<std::string> weights;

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
  }

  // `base` with the config file's keys, then the single overrides, applied.
  DeformConfig resolve(DeformConfig base) const {
    DeformConfig c = config.empty() ? std::move(base) : load_deform_config(config, std::move(base));
    if (iterations >= 0) c.iterations = iterations;
    if (seed >= 0) c.seed = static_cast<std::uint64_t>(seed);
    for (const std::string& w : weights) set_weight(c, w);
    return c;
  }
};

}  // namespace gg::cli
