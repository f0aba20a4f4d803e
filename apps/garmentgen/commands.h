// Subcommand registration: each apps/garmentgen/cmd_<name>.cpp adds one subcommand to the CLI and
// sets its callback. Parsing only; the work lives in the library.
#pragma once

#include <CLI/CLI.hpp>

namespace gg::cli {

void register_inspect(CLI::App& app);
void register_deform(CLI::App& app);
void register_compare(CLI::App& app);
void register_shape(CLI::App& app);
void register_render(CLI::App& app);
void register_generate(CLI::App& app);
void register_inflate(CLI::App& app);
void register_texture(CLI::App& app);
void register_paint(CLI::App& app);
void register_body(CLI::App& app);
void register_fit(CLI::App& app);
void register_serve(CLI::App& app);
void register_simulate(CLI::App& app);
void register_resize(CLI::App& app);
void register_batch(CLI::App& app);
void register_templates(CLI::App& app);
void register_evaluate(CLI::App& app);

}  // namespace gg::cli
